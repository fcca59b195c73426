// The blow-up limits (physics.md §4) both engines apply, at the same points: every
// safety.check_interval_s and at the end of every advance(). One grain fails when a
// position or velocity is not finite, when it is faster than the runaway speed, or
// when its centre leaves the allowed box (hopper: sideways, one largest diameter
// beyond a side wall; free scene: the [domain] box, or the box around the initial
// grains and walls that the DEM engine's cell grid spans).
#pragma once
#include <cstdint>
#include <string>

#include "scene.hpp"

namespace hopper {

enum class BlowUp : std::uint8_t { none, non_finite, runaway, sideways, outside_domain };

struct BlowUpLimits {
  double max_speed_m_s;        // safety.max_speed_m_s, or (0) 10 x impact_speed(scene)
  double xmin_m, xmax_m;       // allowed grain centres
  double ymin_m, ymax_m;       // -inf, +inf in hopper scenes (the bottom recycles)
  bool hopper;                 // sideways (hopper) or outside the domain (free)

  // Neither allocates nor formats.
  BlowUp check(double x, double y, double vx, double vy, double omega) const;
  // What check() found, for the message: "grain 12 moves at ..." (formats).
  std::string describe(BlowUp what, std::uint32_t id, double x, double y, double vx, double vy) const;
};

// The runaway-speed default: 10 x the free-fall speed over the domain plus initial speeds.
inline constexpr double kRunawaySpeedFactor = 10;
// Hopper scenes: how far (in largest diameters) a centre may lie beyond a side wall.
inline constexpr double kSidewaysMarginDiameters = 1;
// Free scenes without a [domain]: margin around the initial grains and walls, in largest diameters.
inline constexpr double kDerivedDomainMarginDiameters = 20;

BlowUpLimits blow_up_limits(const Scene& scene);

}  // namespace hopper
