#include "box2d_state_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/material.hpp"

namespace hopper {
namespace {
[[noreturn]] void corrupt(const std::string& what) { throw std::runtime_error("box2d state is corrupt: " + what); }
}  // namespace

Box2dStateCheck::Box2dStateCheck(const Scene& scene, double length_scale, std::uint64_t grain_count)
    : scene_(scene), s_(length_scale) {
  double d_lo = scene.grains.small_diameter_m * (1.0 - scene.grains.polydispersity), d_hi = scene.max_diameter();
  if (scene.kind == SceneKind::free && !scene.grains_init.empty()) {
    d_lo = 1e300, d_hi = 0;
    for (const auto& g : scene.grains_init) d_lo = std::min(d_lo, g.diameter_m), d_hi = std::max(d_hi, g.diameter_m);
  }
  r_lo_ = 0.5 * d_lo * (1 - 1e-9), r_hi_ = 0.5 * d_hi * (1 + 1e-9);
  // Called after the file's bytes were found to hold grain_count records: bounded.
  active_.reserve(std::size_t(grain_count));
}

void Box2dStateCheck::grain(std::uint64_t id, double radius_m, double mass_kg, std::uint8_t species,
                            std::uint8_t active, const float (&body)[6], const double (&target)[5]) {
  if (!(radius_m > 0 && radius_m >= r_lo_ && radius_m <= r_hi_))
    corrupt(fmt::format("grain {} has radius {:.6g} m, outside the scene's [{:.6g}, {:.6g}] m", id, radius_m,
                        r_lo_, r_hi_));
  const double m = disk_mass(scene_, radius_m);
  if (!(std::abs(mass_kg - m) <= 1e-9 * m)) corrupt(fmt::format("grain {}: mass does not match its radius", id));
  if (species > 1 || active > 1) corrupt(fmt::format("grain {}: species {} / active {} (expected 0 or 1)", id, species, active));
  for (float f : body)
    if (!std::isfinite(f)) corrupt(fmt::format("grain {}: non-finite position, angle or velocity", id));
  for (double d : target)
    if (!std::isfinite(d)) corrupt(fmt::format("grain {}: non-finite re-entry target", id));
  active_.push_back(active);
  if (active) x_.push_back(body[0] / s_), y_.push_back(body[1] / s_), r_.push_back(radius_m);
}

void Box2dStateCheck::finish(const std::vector<std::uint32_t>& queue) const {
  const std::size_t n = active_.size();
  std::vector<std::uint8_t> queued(n, 0);
  for (const std::uint32_t id : queue) {
    if (id >= n) corrupt(fmt::format("recycling queue names grain {} of {}", id, n));
    if (queued[id]) corrupt(fmt::format("recycling queue names grain {} twice", id));
    queued[id] = 1;
  }
  // Inactive grains not queued were removed for good (RemoveMode::leave).
  for (std::size_t id = 0; id < n; ++id)
    if (active_[id] && queued[id]) corrupt(fmt::format("grain {} is active but in the recycling queue", id));

  // Overlaps of active grains, by a sweep along x (see engine/dem_state_check.cpp).
  std::vector<std::uint32_t> order(x_.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return x_[a] < x_[b]; });
  const double r_max = r_.empty() ? 0 : *std::max_element(r_.begin(), r_.end());
  const double lim = scene_.safety.max_overlap_fraction;
  for (std::size_t p = 0; p < order.size(); ++p) {
    const std::uint32_t a = order[p];
    for (std::size_t q = p + 1; q < order.size() && x_[order[q]] - x_[a] < r_[a] + r_max; ++q) {
      const std::uint32_t b = order[q];
      const double dx = x_[a] - x_[b], dy = y_[a] - y_[b], rs = r_[a] + r_[b];
      if (std::abs(dy) >= rs || dx * dx + dy * dy >= rs * rs) continue;
      const double ov = (rs - std::sqrt(dx * dx + dy * dy)) / std::min(r_[a], r_[b]);
      if (ov > lim)
        corrupt(fmt::format("two grains overlap by {:.3g} of the smaller radius (limit safety.max_overlap_fraction "
                            "= {:g})",
                            ov, lim));
    }
  }
}

}  // namespace hopper
