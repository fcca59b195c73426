#include "blow_up_limits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hopper_walls.hpp"
#include "material.hpp"

namespace hopper {

BlowUpLimits blow_up_limits(const Scene& s) {
  const double inf = std::numeric_limits<double>::infinity(), dmax = s.max_diameter();
  BlowUpLimits L{};
  L.max_speed_m_s = s.safety.max_speed_m_s > 0 ? s.safety.max_speed_m_s : kRunawaySpeedFactor * impact_speed(s);
  L.hopper = s.kind == SceneKind::hopper;
  if (L.hopper) {
    const double m = kSidewaysMarginDiameters * dmax;
    L.xmin_m = -m, L.xmax_m = s.hopper.width_m + m, L.ymin_m = -inf, L.ymax_m = inf;
  } else if (s.domain.xmax_m > s.domain.xmin_m) {
    L.xmin_m = s.domain.xmin_m, L.xmax_m = s.domain.xmax_m, L.ymin_m = s.domain.ymin_m, L.ymax_m = s.domain.ymax_m;
  } else {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const auto& g : s.grains_init)
      x0 = std::min(x0, g.x_m), x1 = std::max(x1, g.x_m), y0 = std::min(y0, g.y_m), y1 = std::max(y1, g.y_m);
    for (const auto& w : scene_walls(s, false))
      x0 = std::min({x0, w.x0_m, w.x1_m}), x1 = std::max({x1, w.x0_m, w.x1_m}),
      y0 = std::min({y0, w.y0_m, w.y1_m}), y1 = std::max({y1, w.y0_m, w.y1_m});
    const double m = kDerivedDomainMarginDiameters * dmax;
    L.xmin_m = x0 - m, L.xmax_m = x1 + m, L.ymin_m = y0 - m, L.ymax_m = y1 + m;
  }
  return L;
}

BlowUp BlowUpLimits::check(double x, double y, double vx, double vy, double omega) const {
  const double v2 = vx * vx + vy * vy;
  if (!std::isfinite(x + y + v2 + omega)) return BlowUp::non_finite;
  if (v2 > max_speed_m_s * max_speed_m_s) return BlowUp::runaway;
  if (x < xmin_m || x > xmax_m) return hopper ? BlowUp::sideways : BlowUp::outside_domain;
  if (y < ymin_m || y > ymax_m) return BlowUp::outside_domain;
  return BlowUp::none;
}

std::string BlowUpLimits::describe(BlowUp what, std::uint32_t id, double x, double y, double vx, double vy) const {
  switch (what) {
    case BlowUp::none: return fmt::format("grain {} is within the limits", id);
    case BlowUp::non_finite: return fmt::format("grain {} has a non-finite position or velocity", id);
    case BlowUp::runaway:
      return fmt::format("grain {} moves at {:.4g} m/s, above the runaway limit {:.4g} m/s (safety.max_speed_m_s)", id,
                         std::hypot(vx, vy), max_speed_m_s);
    case BlowUp::sideways:
      return fmt::format("grain {} left the hopper sideways at x = {:.4g} mm (allowed [{:.4g}, {:.4g}] mm)", id,
                         x * 1e3, xmin_m * 1e3, xmax_m * 1e3);
    case BlowUp::outside_domain:
      return fmt::format("grain {} left the domain at ({:.4g}, {:.4g}) mm (allowed x [{:.4g}, {:.4g}], y [{:.4g}, "
                         "{:.4g}] mm)",
                         id, x * 1e3, y * 1e3, xmin_m * 1e3, xmax_m * 1e3, ymin_m * 1e3, ymax_m * 1e3);
  }
  return {};
}

}  // namespace hopper
