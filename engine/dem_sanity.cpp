// Blow-up detection (physics.md §4): non-finite values, runaway speeds, grains leaving the
// domain, deep overlaps. The check itself neither allocates nor formats; the diagnosis
// (step, grains, likely cause) is formatted only when it fails.
#include "dem_engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/material.hpp"
#include "core/segment_geometry.hpp"

namespace hopper {

double DemEngine::max_overlap_fraction() const {
  double worst = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::uint32_t a = pairs_.i[k], b = pairs_.j[k];
    const double dx = g_.x[a] - g_.x[b], dy = g_.y[a] - g_.y[b], d = std::sqrt(dx * dx + dy * dy);
    worst = std::max(worst, (g_.radius[a] + g_.radius[b] - d) / std::min(g_.radius[a], g_.radius[b]));
  }
  return worst;
}

void DemEngine::blow_up(const std::string& what, const std::string& cause) const {
  throw SimulationError(fmt::format("{}: simulation stopped at step {} (t = {:.6g} s): {}. Likely cause: {}",
                                    scene_.source, step_, time(), what, cause));
}

void DemEngine::check_sanity() const {
  const std::size_t n = g_.size();
  // Only called with a failure: the check itself must not allocate or format.
  const auto dt_cause = [this] {
    const auto st = stability(scene_);
    return fmt::format("the time step is too large for the contact stiffness (time.dt_s = {:g} s, stability limit "
                       "{:.3g} s){}",
                       dt_, st.dt_limit_s, st.ok ? "; or grains were placed overlapping" : "");
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!g_.active[k]) continue;
    const BlowUp b = limits_.check(g_.x[k], g_.y[k], g_.vx[k], g_.vy[k], g_.omega[k]);
    if (b == BlowUp::none) continue;
    const std::string what = limits_.describe(b, g_.id[k], g_.x[k], g_.y[k], g_.vx[k], g_.vy[k]);
    switch (b) {
      case BlowUp::runaway: blow_up(what, "energy is growing without input: " + dt_cause());
      case BlowUp::sideways: blow_up(what, "it tunnelled through a side wall: " + dt_cause());
      case BlowUp::outside_domain: blow_up(what, "the [domain] box is too small for this scene, or " + dt_cause());
      default: blow_up(what, dt_cause());
    }
  }
  const double lim = scene_.safety.max_overlap_fraction;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::uint32_t a = pairs_.i[k], b = pairs_.j[k];
    const double rs = g_.radius[a] + g_.radius[b];
    const double dx = g_.x[a] - g_.x[b], dy = g_.y[a] - g_.y[b];
    if (dx * dx + dy * dy >= rs * rs) continue;
    const double ov = (rs - std::sqrt(dx * dx + dy * dy)) / std::min(g_.radius[a], g_.radius[b]);
    if (ov > lim)
      blow_up(fmt::format("grains {} and {} overlap by {:.3g} of the smaller radius (limit "
                          "safety.max_overlap_fraction = {:g})",
                          g_.id[a], g_.id[b], ov, lim),
              dt_cause());
  }
  for (std::size_t a = 0; a + 1 < walls_list_.start.size(); ++a)
    for (std::uint32_t e = walls_list_.start[a]; e < walls_list_.start[a + 1]; ++e) {
      const Point q = closest_point(walls_[walls_list_.wall[e]], g_.x[a], g_.y[a]);
      const double dx = g_.x[a] - q.x, dy = g_.y[a] - q.y;
      const double ov = (g_.radius[a] - std::sqrt(dx * dx + dy * dy)) / g_.radius[a];
      if (ov > lim)
        blow_up(fmt::format("grain {} overlaps wall {} by {:.3g} of its radius (limit safety.max_overlap_fraction "
                            "= {:g})",
                            g_.id[a], walls_list_.wall[e], ov, lim),
                dt_cause());
    }
}

}  // namespace hopper
