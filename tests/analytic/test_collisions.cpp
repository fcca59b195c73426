// Closed-form checks with 2D-disk constants: restitution, Hertz contact time, free fall,
// energy conservation (physics.md §3-4).
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "engine/dem_engine.hpp"
#include "core/material.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
struct Collision {
  double restitution, contact_time;
};

// Two small grains head-on at relative speed v; returns the measured e and contact duration.
Collision head_on(double e, bool clamp, double v = 1.0, double dt = 1e-7) {
  const double d = 2e-3;
  Scene s = test::free_scene({{-0.5 * d - 1e-5, 0, 0.5 * v, 0, 0, d}, {0.5 * d + 1e-5, 0, -0.5 * v, 0, 0, d}});
  s.material.restitution = e;
  s.contact.clamp_attractive = clamp;
  s.time.dt_s = dt;
  s.safety.check_interval_s = 1e-5;
  DemEngine eng(s);
  eng.rebuild_lists(false);
  eng.compute_forces();
  int in_contact = 0;
  bool touched = false;
  for (int k = 0; k < 2000000; ++k) {
    eng.step_once();
    const auto& g = eng.grains();
    const double gap = std::abs(g.x[1] - g.x[0]) - 0.5 * (2 * d);
    if (gap < 0) ++in_contact, touched = true;
    if (touched && gap > 0) break;
  }
  const auto& g = eng.grains();
  const int a = g.id[0] == 0 ? 0 : 1, b = 1 - a;
  return {(g.vx[b] - g.vx[a]) / v, in_contact * dt};
}
}  // namespace

TEST(Analytic, RestitutionIsExactWithoutClamp) {
  for (double e : {0.1, 0.5, 0.9}) {
    const auto c = head_on(e, false);
    EXPECT_NEAR(c.restitution, e, 0.005 * e) << "e = " << e;
    const auto cl = head_on(e, true);
    // The clamp removes the attractive end of the contact: less dissipation, higher e.
    EXPECT_GT(cl.restitution, c.restitution) << "e = " << e;
    fmt::print("restitution e = {:.2f}: measured {:.5f} (no clamp), {:.5f} (clamp)\n", e, c.restitution,
               cl.restitution);
  }
}

TEST(Analytic, RestitutionDoesNotDependOnSpeed) {
  for (double v : {0.05, 0.5, 3.0}) EXPECT_NEAR(head_on(0.5, false, v).restitution, 0.5, 0.0025) << v;
}

TEST(Analytic, HertzContactTimeAtElasticLimit) {
  Scene s = default_scene();
  const double r = 1e-3, m = disk_mass(s, r);
  const auto gg = grain_grain_material(s);
  for (double v : {0.1, 1.0}) {
    const auto c = head_on(1.0, false, v, 5e-8);
    const double expect = hertz_contact_time(gg.e_star, 0.5 * r, 0.5 * m, v);
    EXPECT_NEAR(c.contact_time, expect, 0.02 * expect) << "v = " << v;
    EXPECT_NEAR(c.restitution, 1.0, 1e-3);
    fmt::print("contact time at v = {} m/s: measured {:.6g} s, Hertz {:.6g} s, error {:.3f} %\n", v, c.contact_time,
               expect, 100 * (c.contact_time / expect - 1));
  }
}

TEST(Analytic, FreeFallIsExactToRoundOff) {
  const double g = 9.81, y0 = 0.1, v0 = 0.3;
  Scene s = test::free_scene({{0.0, y0, 0.1, v0, 2.0, 2e-3}}, {}, g);
  DemEngine e(s);
  e.advance(0.1);
  const double t = e.time();
  const auto& gr = e.grains();
  // Velocity Verlet is exact for a constant force: what remains is round-off, at most a few
  // ulps per step of the velocity scale.
  const double ulps = double(e.step()) * 4 * std::numeric_limits<double>::epsilon() * (std::abs(v0) + g * t);
  EXPECT_NEAR(gr.y[0], y0 + v0 * t - 0.5 * g * t * t, ulps * t);
  EXPECT_NEAR(gr.vy[0], v0 - g * t, ulps);
  EXPECT_NEAR(gr.x[0], 0.1 * t, 1e-14);
  EXPECT_DOUBLE_EQ(gr.omega[0], 2.0);  // no torque, no change
}

namespace {
double total_energy(const DemEngine& e, const Scene& s) {
  const auto& g = e.grains();
  double en = e.kinetic_energy();
  const auto gg = grain_grain_material(s), gw = grain_wall_material(s);
  for (std::size_t a = 0; a < g.size(); ++a)
    for (std::size_t b = a + 1; b < g.size(); ++b) {
      const double d = g.radius[a] + g.radius[b] - std::hypot(g.x[a] - g.x[b], g.y[a] - g.y[b]);
      if (d > 0) en += 8.0 / 15.0 * gg.e_star * std::sqrt(g.radius[a] * g.radius[b] / (g.radius[a] + g.radius[b])) *
                       std::pow(d, 2.5);
    }
  for (std::size_t a = 0; a < g.size(); ++a)
    for (const auto& w : s.walls) {
      const double ex = w.x1_m - w.x0_m, ey = w.y1_m - w.y0_m;
      const double u = std::clamp(((g.x[a] - w.x0_m) * ex + (g.y[a] - w.y0_m) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
      const double d = g.radius[a] - std::hypot(g.x[a] - w.x0_m - u * ex, g.y[a] - w.y0_m - u * ey);
      if (d > 0) en += 8.0 / 15.0 * gw.e_star * std::sqrt(g.radius[a]) * std::pow(d, 2.5);
    }
  return en;
}

double energy_drift(double dt) {
  // 30 grains in a 20 mm box, e = 1, mu = 0, no gravity: energy is conserved exactly by the model.
  std::vector<GrainInit> gr;
  for (int k = 0; k < 30; ++k)
    gr.push_back({-8e-3 + 3e-3 * (k % 6), -6e-3 + 3e-3 * (k / 6), 0.3 * std::sin(k * 1.7), 0.3 * std::cos(k * 2.3), 0,
                  k % 2 ? 2e-3 : 2.4e-3});
  const double L = 0.01;
  Scene s = test::free_scene(gr, {{-L, -L, L, -L}, {L, -L, L, L}, {L, L, -L, L}, {-L, L, -L, -L}});
  s.material.restitution = 1.0;
  s.material.friction = 0.0;
  s.material.wall_friction = 0.0;
  s.time.dt_s = dt;
  s.time.allow_unstable = true;
  DemEngine e(s);
  e.rebuild_lists(false);
  e.compute_forces();
  const double e0 = total_energy(e, s);
  double worst = 0;
  for (int k = 0; k < 20; ++k) {
    e.advance(0.001);
    worst = std::max(worst, std::abs(total_energy(e, s) - e0) / e0);
  }
  return worst;
}
}  // namespace

TEST(Analytic, ElasticFrictionlessConservesEnergyBetterWithSmallerDt) {
  const double d1 = energy_drift(2e-6), d2 = energy_drift(1e-6), d3 = energy_drift(5e-7);
  fmt::print("energy error, e = 1, mu = 0: dt 2e-6: {:.3g}, 1e-6: {:.3g}, 5e-7: {:.3g}\n", d1, d2, d3);
  EXPECT_LT(d2, 1e-3);
  EXPECT_LT(d3, d2);
  EXPECT_LT(d2, d1);
}
