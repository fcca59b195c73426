// Friction against the plate of the tilted cell (physics.md §3.1), DEM engine: a single
// disk on the plate, no walls, no contacts. Sliding: constant deceleration
// g (sin(tilt) +- mu_p cos(tilt)) along the slope (mu_p g across a level plate), stopping
// distance v0^2 / (2a), then at rest for good (static friction holds it while
// mu_p cos(tilt) > sin(tilt)). Spin: omega falls at M/I = (4/3) mu_s g cos(tilt) / r.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/scene_reader.hpp"
#include "engine/dem_engine.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
constexpr double kG = 9.81, kR = 1e-3;

Scene plate_scene(double tilt_deg, double mu, double vx, double vy, double omega, double mu_spin = -1) {
  return test::plate_scene(tilt_deg, mu, vx, vy, omega, mu_spin, kG, kR);
}

double rad(double deg) { return deg * std::numbers::pi / 180; }

struct Slide {
  double decel, distance, t_stop;  // measured over the first 0.02 s; where and when it stopped
  double x_rest, y_rest, vx_rest, vy_rest;  // 0.2 s after the stop
};

// Runs until the disk stops (speed exactly 0), then 0.2 s more.
Slide slide(const Scene& s) {
  DemEngine e(s);
  const auto& g = e.grains();
  const double v0 = std::hypot(s.grains_init[0].vx_m_s, s.grains_init[0].vy_m_s);
  e.advance(0.02);
  Slide r{};
  r.decel = (v0 - std::hypot(g.vx[0], g.vy[0])) / e.time();
  while (g.vx[0] != 0 || g.vy[0] != 0) {
    e.advance(1e-4);
    if (e.time() > 10) break;
  }
  r.t_stop = e.time();
  r.distance = std::hypot(g.x[0], g.y[0]);
  const double xs = g.x[0], ys = g.y[0];
  e.advance(0.2);
  r.x_rest = g.x[0] - xs, r.y_rest = g.y[0] - ys, r.vx_rest = g.vx[0], r.vy_rest = g.vy[0];
  std::printf("dem plate: a %.8g m/s^2, stop %.8g mm at %.4g s\n", r.decel, 1e3 * r.distance, r.t_stop);
  return r;
}
}  // namespace

TEST(PlateFriction, DiskAcrossALevelPlateDeceleratesAtMuGAndStops) {
  const double mu = 0.3, v0 = 0.3, a = mu * kG;  // tilt 0: g* = 0, N = m g
  const Slide r = slide(plate_scene(0, mu, v0, 0, 0));
  EXPECT_NEAR(r.decel, a, 0.005 * a);
  EXPECT_NEAR(r.distance, v0 * v0 / (2 * a), 0.005 * v0 * v0 / (2 * a));
  EXPECT_NEAR(r.t_stop, v0 / a, 1e-3);  // stop found within 1e-4 s steps
  EXPECT_EQ(r.x_rest, 0.0);             // stopped exactly: no drift, no jitter
  EXPECT_EQ(r.y_rest, 0.0);
  EXPECT_EQ(r.vx_rest, 0.0);
  EXPECT_EQ(r.vy_rest, 0.0);
}

TEST(PlateFriction, DiskThrownUpTheTiltedPlateDeceleratesAtGSinPlusMuGCosAndStaysUp) {
  const double tilt = 18, mu = 0.5, v0 = 0.3;  // mu_p > tan 18 deg = 0.325: static friction holds it
  const double a = kG * (std::sin(rad(tilt)) + mu * std::cos(rad(tilt)));
  const Slide r = slide(plate_scene(tilt, mu, 0, v0, 0));
  EXPECT_NEAR(r.decel, a, 0.005 * a);
  EXPECT_NEAR(r.distance, v0 * v0 / (2 * a), 0.005 * v0 * v0 / (2 * a));
  EXPECT_EQ(r.y_rest, 0.0);  // g* pulls, the plate holds it exactly
  EXPECT_EQ(r.vy_rest, 0.0);
  EXPECT_EQ(r.x_rest, 0.0);
}

TEST(PlateFriction, DiskSlidingDownTheTiltedPlateDeceleratesAtMuGCosMinusGSin) {
  const double tilt = 18, mu = 0.5, v0 = 0.3;
  const double a = kG * (mu * std::cos(rad(tilt)) - std::sin(rad(tilt)));  // 1.63 m/s^2
  const Slide r = slide(plate_scene(tilt, mu, 0, -v0, 0));
  EXPECT_NEAR(r.decel, a, 0.005 * a);
  EXPECT_NEAR(r.distance, v0 * v0 / (2 * a), 0.005 * v0 * v0 / (2 * a));
  EXPECT_EQ(r.y_rest, 0.0);
  EXPECT_EQ(r.vy_rest, 0.0);
}

TEST(PlateFriction, BelowTanTiltTheDiskSlidesDownAtGSinMinusMuGCos) {
  const double tilt = 18, mu = 0.2;
  const Scene s = plate_scene(tilt, mu, 0, 0, 0);
  DemEngine e(s);
  e.advance(0.1);
  const double a = kG * (std::sin(rad(tilt)) - mu * std::cos(rad(tilt)));
  EXPECT_NEAR(-e.grains().vy[0] / e.time(), a, 0.005 * a);
  EXPECT_NEAR(-e.grains().y[0], 0.5 * a * e.time() * e.time(), 0.005 * 0.5 * a * e.time() * e.time());
  EXPECT_EQ(e.grains().vx[0], 0.0);
}

TEST(PlateFriction, SpinDecaysLinearlyAtTwoThirdsMuNrOverIAndStays) {
  const double tilt = 18, mu = 0.5, w0 = 50;
  const double alpha = 4.0 / 3.0 * mu * kG * std::cos(rad(tilt)) / kR;  // M/I, M = (2/3) mu N r, I = m r^2/2
  DemEngine e(plate_scene(tilt, mu, 0, 0, w0));
  const auto& g = e.grains();
  e.advance(0.002);  // it stops at w0 / alpha = 8.0 ms
  EXPECT_NEAR((w0 - g.omega[0]) / e.time(), alpha, 0.005 * alpha);
  std::printf("dem plate: spin decay %.8g rad/s^2 (expected %.8g)\n", (w0 - g.omega[0]) / e.time(), alpha);
  e.advance(0.004);
  EXPECT_NEAR((w0 - g.omega[0]) / e.time(), alpha, 0.005 * alpha);
  while (g.omega[0] != 0 && e.time() < 1) e.advance(1e-4);
  EXPECT_NEAR(e.time(), w0 / alpha, 2e-4);
  e.advance(0.1);
  EXPECT_EQ(g.omega[0], 0.0);  // stays stopped, no jitter
  EXPECT_EQ(g.x[0], 0.0);      // and never moved: mu > tan(tilt)
  EXPECT_EQ(g.y[0], 0.0);
}

TEST(PlateFriction, SpinFrictionHasItsOwnCoefficient) {
  const double w0 = -40, mu_s = 0.9;  // clockwise spin, level plate
  const double alpha = 4.0 / 3.0 * mu_s * kG / kR;
  DemEngine e(plate_scene(0, 0.3, 0, 0, w0, mu_s));
  e.advance(0.002);
  EXPECT_NEAR((e.grains().omega[0] - w0) / e.time(), alpha, 0.005 * alpha);
  DemEngine off(plate_scene(0, 0.3, 0, 0, w0, 0));  // spin friction off, sliding on
  off.advance(0.01);
  EXPECT_EQ(off.grains().omega[0], w0);
}

TEST(PlateFriction, OffByDefaultAndThenTheFrictionCodeIsNotRun) {
  Scene d = default_scene();
  EXPECT_EQ(d.plate.friction, 0.0);
  EXPECT_FALSE(d.plate.on());
  // Not written at its default: the canonical TOML, hence every scene hash, is unchanged.
  EXPECT_EQ(canonical_toml(d).find("plate"), std::string::npos);
  d.plate.friction = 0.25;
  EXPECT_NE(canonical_toml(d).find("[plate]\nfriction = 0.25\n"), std::string::npos);
  EXPECT_TRUE(d.plate.on());

  const Scene off = plate_scene(18, 0, 0.3, 0.2, 10);
  DemEngine e(off);
  EXPECT_FALSE(e.plate_friction_on());  // the step compiled without plate friction
  EXPECT_TRUE(DemEngine(plate_scene(18, 0.1, 0, 0, 0)).plate_friction_on());
  EXPECT_TRUE(DemEngine(plate_scene(18, 0, 0, 0, 0, 0.1)).plate_friction_on());  // spin only
  e.advance(0.05);  // free flight under g*, as without the option
  const double gs = off.gravity.effective(), t = e.time();
  EXPECT_EQ(e.grains().vx[0], 0.3);
  EXPECT_EQ(e.grains().omega[0], 10.0);
  EXPECT_NEAR(e.grains().vy[0], 0.2 - gs * t, 1e-12);
}
