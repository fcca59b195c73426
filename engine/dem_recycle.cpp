// Recycling through the bottom (physics.md §1) and the grain edits of unclogging actions:
// a grain below y = 0 re-enters at y + H (x and velocity kept, moved sideways to a free
// spot, or queued until one is free); a removed grain waits at rest in the same queue.
#include "dem_engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hopper {

void DemEngine::recycle() {
  const std::size_t n = g_.size();
  bool any = !queue_.empty();
  for (std::size_t k = 0; k < n && !any; ++k) any = g_.active[k] && g_.y[k] < 0;
  if (!any) return;
  const double H = scene_.hopper.height_m, W = scene_.hopper.width_m;
  // Grains that have just left join the queue behind those waiting, in id order (not
  // storage order: the list builds sort the grains in space), frozen below the hopper,
  // velocity kept for re-entry (core/recycle.hpp).
  for (std::size_t id = 0; id < n; ++id) {
    const std::uint32_t k = index_of_id_[id];
    if (!g_.active[k] || g_.y[k] >= 0) continue;
    g_.active[k] = 0, g_.fresh[k] = 1;
    queue_.push_back(std::uint32_t(id));
    need_build_ = true;
  }
  // Each re-enters at y + H, in queue order, beside the grains near that height.
  double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
  for (const std::uint32_t id : queue_) {
    const double ty = g_.y[index_of_id_[id]] + H;
    ylo = std::min(ylo, ty), yhi = std::max(yhi, ty);
  }
  near_.begin(ylo, yhi, scene_.max_diameter());
  for (std::size_t k = 0; k < n; ++k)
    if (g_.active[k]) near_.add_if_near(g_.x[k], g_.y[k], g_.radius[k]);
  std::size_t kept = 0;
  for (std::size_t q = 0; q < queue_.size(); ++q) {
    const std::uint32_t k = index_of_id_[queue_[q]];
    const double ty = g_.y[k] + H;
    const auto fx = near_.place(g_.x[k], ty, g_.radius[k], 0.0, W);
    if (!fx) {  // retried at the next check, in the same order
      queue_[kept++] = queue_[q];
      continue;
    }
    g_.x[k] = *fx, g_.y[k] = ty;
    g_.generation[k]++, g_.fresh[k] = 1, g_.active[k] = 1;
    stats_.recycled++;
    need_build_ = true;
  }
  queue_.resize(kept);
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
