// Recycling through the bottom (SPEC 1) and the grain edits of unclogging actions:
// a grain below y = 0 re-enters at y + H (x and velocity kept, moved sideways to a free
// spot, or queued until one is free); a removed grain waits at rest in the same queue.
#include "dem_engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hopper {

void DemEngine::recycle() {
  const std::size_t n = g_.size();
  bool any = !queue_.empty();
  for (std::size_t k = 0; k < n && !any; ++k) any = g_.active[k] && g_.y[k] < 0;
  if (!any) return;
  const double H = scene_.hopper.height_m, W = scene_.hopper.width_m, reach = 2 * scene_.max_diameter();
  top_scratch_.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (g_.active[k] && g_.y[k] > H - 2 * reach) top_scratch_.push_back({g_.x[k], g_.y[k], g_.radius[k]});
  auto place = [&](std::size_t k) {
    const double ty = g_.y[k] + H;
    auto fx = free_spot_x(g_.x[k], ty, g_.radius[k], top_scratch_, 0.0, W);
    if (!fx) return false;
    g_.x[k] = *fx, g_.y[k] = ty;
    g_.generation[k]++, g_.fresh[k] = 1, g_.active[k] = 1;
    top_scratch_.push_back({g_.x[k], g_.y[k], g_.radius[k]});
    stats_.recycled++;
    need_build_ = true;
    return true;
  };
  // The queue first (FIFO), then grains that have just left, in id order (not storage order:
  // the list builds sort the grains in space).
  std::size_t kept = 0;
  for (std::size_t q = 0; q < queue_.size(); ++q) {
    const std::uint32_t k = index_of_id_[queue_[q]];
    if (!place(k)) queue_[kept++] = queue_[q];
  }
  queue_.resize(kept);
  for (std::size_t id = 0; id < n; ++id) {
    const std::uint32_t k = index_of_id_[id];
    if (!g_.active[k] || g_.y[k] >= 0) continue;
    if (!place(k)) {  // wait, frozen below the hopper, velocity kept for re-entry
      g_.active[k] = 0;
      g_.fresh[k] = 1;
      queue_.push_back(g_.id[k]);
      need_build_ = true;
    }
  }
  stats_.max_queue = std::max<std::uint64_t>(stats_.max_queue, queue_.size());
}

void DemEngine::remove_grains(std::span<const std::uint32_t> ids, RemoveMode mode) {
  for (const std::uint32_t id : reentry_order(ids)) {
    if (id >= g_.size()) continue;
    const std::uint32_t k = index_of_id_[id];
    if (!g_.active[k]) continue;
    g_.active[k] = 0, g_.fresh[k] = 1;  // its springs go at the next build
    g_.vx[k] = g_.vy[k] = g_.omega[k] = 0;
    if (mode == RemoveMode::reenter) {
      g_.y[k] = -g_.radius[k];  // re-enters at y + H: just below the top
      queue_.push_back(id);
    }
  }
  need_build_ = true;
}

void DemEngine::kick_grains(std::span<const GrainKick> kicks) {
  for (const GrainKick& q : kicks) {
    if (q.id >= g_.size()) continue;
    const std::uint32_t k = index_of_id_[q.id];
    if (!g_.active[k]) continue;
    g_.vx[k] = q.vx, g_.vy[k] = q.vy, g_.omega[k] = q.omega;
  }
}

}  // namespace hopper
