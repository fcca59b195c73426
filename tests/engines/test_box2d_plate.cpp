// Friction against the plate of the tilted cell in the Box2D baseline (physics.md §3.1): a
// b2FrictionJoint from each grain to a static ground body. The same single-disk checks as
// the DEM engine's (tests/analytic/test_plate.cpp), in physical units: the deceleration,
// the stopping distance v0^2 / (2a) (Box2D's symplectic Euler: - v0 dt/2, 0.1 % here) and
// the spin's decay at (4/3) mu g cos(tilt) / r, within 0.5 %, and at rest afterwards.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "box2d_baseline/box2d_engine.hpp"
#include "core/scene_reader.hpp"
#include "tests/test_util.hpp"

namespace {
using namespace hopper;
constexpr double kG = 9.81, kR = 1e-3;

double rad(double deg) { return deg * std::numbers::pi / 180; }

Scene plate_scene(double tilt_deg, double mu, double vx, double vy, double omega, double mu_spin = -1) {
  return test::plate_scene(tilt_deg, mu, vx, vy, omega, mu_spin, kG, kR);
}

Snapshot state(const Box2dEngine& e) {
  Snapshot s;
  e.snapshot(s);
  return s;
}

struct Slide {
  double decel, distance, drift, v_rest;
};

Slide slide(const Scene& s) {
  Box2dEngine e(s);
  const double v0 = std::hypot(s.grains_init[0].vx_m_s, s.grains_init[0].vy_m_s);
  e.advance(0.02);
  Snapshot p = state(e);
  Slide r{};
  r.decel = (v0 - std::hypot(p.vx[0], p.vy[0])) / e.time();
  // Until the speed stops falling (at rest: zero, or float residue of the joint's impulse).
  for (double v = HUGE_VAL; e.time() < 10;) {
    e.advance(s.box2d.dt_s);
    p = state(e);
    const double vn = std::hypot(p.vx[0], p.vy[0]);
    if (vn < 1e-6 * v0 || vn >= v) break;
    v = vn;
  }
  r.distance = std::hypot(p.x[0], p.y[0]);
  e.advance(0.2);
  const Snapshot q = state(e);
  r.drift = std::hypot(q.x[0] - p.x[0], q.y[0] - p.y[0]);
  r.v_rest = std::hypot(q.vx[0], q.vy[0]);
  return r;
}

void expect_slide(const Scene& s, double a) {
  const double v0 = std::hypot(s.grains_init[0].vx_m_s, s.grains_init[0].vy_m_s), d = v0 * v0 / (2 * a);
  const Slide r = slide(s);
  EXPECT_NEAR(r.decel, a, 0.005 * a);
  EXPECT_NEAR(r.distance, d, 0.005 * d);
  const double d_euler = d - 0.5 * v0 * s.box2d.dt_s;  // symplectic Euler's stopping distance
  EXPECT_NEAR(r.distance, d_euler, 1e-3 * d);
  std::printf("box2d plate: a %.6g (expected %.6g, %+.3f %%), stop %.6g mm (v0^2/2a %.6g mm, %+.3f %%)\n", r.decel,
              a, 100 * (r.decel / a - 1), 1e3 * r.distance, 1e3 * d, 100 * (r.distance / d - 1));
  EXPECT_LT(r.drift, 1e-6 * d);  // stays where it stopped
  EXPECT_LT(r.v_rest, 1e-6 * v0);
}
}  // namespace

TEST(Box2dPlateFriction, DiskAcrossALevelPlateDeceleratesAtMuG) {
  expect_slide(plate_scene(0, 0.3, 0.3, 0, 0), 0.3 * kG);
}

TEST(Box2dPlateFriction, DiskUpAndDownTheTiltedPlate) {
  const double t = rad(18), mu = 0.5;
  // Up: 7.70 m/s^2; v0 = 0.6 m/s keeps Euler's -v0 dt/2 at 0.26 % of the distance.
  expect_slide(plate_scene(18, mu, 0, 0.6, 0), kG * (std::sin(t) + mu * std::cos(t)));
  expect_slide(plate_scene(18, mu, 0, -0.3, 0), kG * (mu * std::cos(t) - std::sin(t)));
}

TEST(Box2dPlateFriction, SpinDecaysAtTwoThirdsMuNrOverIAndStops) {
  const double mu = 0.5, w0 = 50, alpha = 4.0 / 3.0 * mu * kG * std::cos(rad(18)) / kR;
  Box2dEngine e(plate_scene(18, mu, 0, 0, w0));
  e.advance(0.004);  // stops at w0 / alpha = 8.0 ms
  const double am = (w0 - state(e).omega[0]) / e.time();
  EXPECT_NEAR(am, alpha, 0.005 * alpha);
  std::printf("box2d plate: spin decay %.6g rad/s^2 (expected %.6g, %+.3f %%)\n", am, alpha, 100 * (am / alpha - 1));
  e.advance(0.1);
  const Snapshot p = state(e);
  EXPECT_LT(std::abs(p.omega[0]), 1e-6 * w0);
  EXPECT_LT(std::hypot(p.x[0], p.y[0]), 1e-9);  // mu > tan(tilt): held in place
}

TEST(Box2dPlateFriction, OffByDefaultFreeFlight) {
  Box2dEngine e(plate_scene(0, 0, 0.3, 0, 20));  // level plate, no friction: nothing slows it
  e.advance(0.05);
  const Snapshot p = state(e);
  EXPECT_NEAR(p.vx[0], 0.3, 1e-6);
  EXPECT_NEAR(p.omega[0], 20, 1e-5);
  Box2dEngine on(plate_scene(0, 0.3, 0.3, 0, 20));
  on.advance(0.05);
  EXPECT_NEAR(state(on).vx[0], 0.3 - 0.3 * kG * 0.05, 1e-3);
}
