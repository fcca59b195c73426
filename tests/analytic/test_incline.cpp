// A disk on an incline (2D-disk constants, I = m r^2 / 2): rolls without slipping with
// a = (2/3) g sin(theta) when tan(theta) < 3 mu, slides with a = g (sin - mu cos) above.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/dem_engine.hpp"
#include "core/material.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
struct Motion {
  double accel, slip_ratio;  // along the slope; (omega r) / v (1 for rolling)
};

Motion roll(double theta_deg, double mu) {
  const double th = theta_deg * M_PI / 180, g = 9.81, r = 1e-3, L = 0.3;
  const Segment wall{0, 0, L * std::cos(th), -L * std::sin(th)};
  Scene probe = default_scene();
  const double m = disk_mass(probe, r);
  const auto gw = grain_wall_material(probe);
  // Start at the static overlap so the disk does not bounce: m g cos = (4/3) E* sqrt(r) d^{3/2}.
  const double d0 = std::pow(m * g * std::cos(th) / (4.0 / 3.0 * gw.e_star * std::sqrt(r)), 2.0 / 3.0);
  const double nx = std::sin(th), ny = std::cos(th), s0 = 0.02;
  const double px = s0 * std::cos(th), py = -s0 * std::sin(th);
  Scene s = test::free_scene({{px + (r - d0) * nx, py + (r - d0) * ny, 0, 0, 0, 2 * r}}, {wall}, g);
  s.material.friction = s.material.wall_friction = mu;
  s.domain = {-0.05, 0.35, -0.35, 0.05};
  DemEngine e(s);
  e.advance(0.005);  // let the contact settle
  auto along = [&] {
    const auto& gr = e.grains();
    return std::make_pair(gr.x[0] * std::cos(th) - gr.y[0] * std::sin(th), gr.vx[0] * std::cos(th) - gr.vy[0] * std::sin(th));
  };
  const auto [s1, v1] = along();
  const double t1 = e.time();
  e.advance(0.1);
  const auto [s2, v2] = along();
  const double a = (v2 - v1) / (e.time() - t1);
  (void)s1, (void)s2;
  // Rolling down-slope clockwise: omega < 0 for motion in +x down the slope.
  return {a, -e.grains().omega[0] * r / v2};
}
}  // namespace

TEST(Analytic, DiskRollsWithoutSlipBelowTanThreeMu) {
  const double g = 9.81;
  for (double th : {10.0, 25.0}) {
    const auto m = roll(th, 0.5);  // tan 25 = 0.47 < 1.5
    const double expect = 2.0 / 3.0 * g * std::sin(th * M_PI / 180);
    EXPECT_NEAR(m.accel, expect, 0.01 * expect) << th;
    EXPECT_NEAR(m.slip_ratio, 1.0, 0.01) << th;
  }
}

TEST(Analytic, DiskSlidesAboveTanThreeMu) {
  const double g = 9.81;
  for (auto [th, mu] : {std::pair{30.0, 0.1}, std::pair{60.0, 0.5}}) {  // tan 30 = 0.58 > 0.3; tan 60 = 1.73 > 1.5
    const auto m = roll(th, mu);
    const double t = th * M_PI / 180, expect = g * (std::sin(t) - mu * std::cos(t));
    EXPECT_NEAR(m.accel, expect, 0.01 * expect) << th;
    EXPECT_LT(m.slip_ratio, 0.95) << th;  // it spins up slower than rolling
  }
}
