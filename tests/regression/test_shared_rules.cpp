// The rules both engines share (issue 17): the re-entry order and placement of recycled
// grains (core/recycle.hpp), the blow-up limits and where they are checked
// (core/blow_up_limits.hpp), and the kinetic energy from the snapshot (core/snapshot.hpp).
// Each test runs the same state through both engines and asks for the same answer.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <memory>
#include <string>

#include "core/blow_up_limits.hpp"
#include "core/material.hpp"
#include "core/recycle.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {

const char* const kEngines[] = {"dem", "box2d"};

// The part of a SimulationError's message between `from` and the next `to`.
std::string part(const std::string& m, const std::string& from, const std::string& to) {
  const auto a = m.find(from);
  if (a == std::string::npos) return "(no '" + from + "' in: " + m + ")";
  return m.substr(a, m.find(to, a + from.size()) - a);
}

// Runs `advance` and returns the SimulationError's message ("" when none).
template <class F>
std::string blow_up_message(F&& advance) {
  try {
    advance();
  } catch (const SimulationError& e) {
    return e.what();
  }
  return "";
}

// Grains removed in one edit, named out of id order, re-enter in id order: three grains
// from one column (the same re-entry spot, x nearly equal) and a grain resting at the
// top just beside that spot, so each is moved sideways past the ones placed before it.
// Both engines place them where free_spot_x puts them in id order with that neighbour,
// and not where the order of the call would.
TEST(RecyclingRules, BothEnginesReenterGrainsQueuedOutOfIdOrderInIdOrder) {
  const Scene s = test::small_hopper({"grains.big_mass_fraction=0"});
  const double r = s.small_radius(), H = s.hopper.height_m, W = s.hopper.width_m, x0 = 0.5 * W;
  // x offsets of a few hundredths of r: no two candidate spots are exactly 2r apart.
  const std::vector<GrainSpec> grains = {{x0 + 0.1 * r, H - r, 0, 0, 0, r, 0},  // 0: resting at the top
                                         {x0, 0.5 * H, 0, 0, 0, r, 0},
                                         {x0 + 0.03 * r, 0.5 * H + 2.2 * r, 0, 0, 0, r, 0},
                                         {x0 + 0.07 * r, 0.5 * H + 4.4 * r, 0, 0, 0, r, 0}};
  auto expected = [&](std::vector<std::uint32_t> order) {
    std::vector<Disk> near = {{grains[0].x, grains[0].y, r}};
    std::vector<double> x(grains.size(), 0);
    for (auto id : order) {
      const auto fx = free_spot_x(grains[id].x, H - r, r, near, 0.0, W);
      x[id] = fx.value();
      near.push_back({x[id], H - r, r});
    }
    return x;
  };
  const auto by_id = expected({1, 2, 3}), by_call = expected({3, 1, 2});
  ASSERT_GT(std::abs(by_id[3] - by_call[3]), 0.2 * r) << "the two orders place alike: the test would not see one";
  std::vector<std::vector<double>> placed;
  for (const char* engine : kEngines) {
    auto sim = make_engine(s, engine, 1);
    sim->add_grains(grains);
    const std::vector<std::uint32_t> out_of_order = {3, 1, 2};
    sim->remove_grains(out_of_order, RemoveMode::reenter);
    Snapshot snap;
    for (int k = 0; k < 100; ++k) {
      sim->advance(sim->time_step());
      sim->snapshot(snap);
      if (snap.active[1] && snap.active[2] && snap.active[3]) break;
    }
    ASSERT_TRUE(snap.active[1] && snap.active[2] && snap.active[3]) << engine << ": not all re-entered";
    // DEM places in double precision; Box2D rounds positions to float (and then moves them a step).
    const double tol = std::string(engine) == "dem" ? 1e-6 * r : 1e-3 * r;
    for (std::uint32_t id : {1u, 2u, 3u}) {
      EXPECT_NEAR(snap.x[id], by_id[id], tol) << engine << ": grain " << id;
      EXPECT_EQ(snap.generation[id], 1u) << engine << ": grain " << id;
    }
    placed.push_back({snap.x[1], snap.x[2], snap.x[3]});
  }
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(placed[0][k], placed[1][k], 1e-3 * r) << "grain " << k + 1;
}

// A free scene without gravity: one grain at `speed` (m/s) along x, far from anything.
Scene one_moving_grain(double speed, double max_speed) {
  Scene s = test::free_scene({{0, 0, speed, 0, 0, 2e-3}}, {}, 0.0);
  s.safety.max_speed_m_s = max_speed;
  return s;
}

// The same runaway limit in both engines: just above it both stop, naming the same
// limit; just below it neither does.
TEST(SanityRules, BothEnginesRefuseTheSameRunawaySpeed) {
  std::vector<std::string> limits;
  for (const char* engine : kEngines) {
    {
      auto sim = make_engine(one_moving_grain(0.101, 0.1), engine, 1);
      const std::string m = blow_up_message([&] { sim->advance(sim->time_step()); });
      ASSERT_FALSE(m.empty()) << engine << ": 0.101 m/s above a 0.1 m/s limit was not stopped";
      limits.push_back(part(m, "above the runaway limit", ")"));
    }
    auto sim = make_engine(one_moving_grain(0.099, 0.1), engine, 1);
    EXPECT_EQ(blow_up_message([&] { sim->advance(0.01); }), "") << engine;
  }
  EXPECT_EQ(limits[0], limits[1]);
  EXPECT_NE(limits[0].find("0.1 m/s"), std::string::npos) << limits[0];
  // The default: 10 x the free-fall speed over the domain plus initial speeds, in both.
  const Scene h = test::small_hopper();
  EXPECT_EQ(blow_up_limits(h).max_speed_m_s, kRunawaySpeedFactor * impact_speed(h));
}

// The same sideways limit in both engines: a grain resting outside the right wall within
// one largest diameter of it is let be; one beyond is stopped, naming the same range.
TEST(SanityRules, BothEnginesRefuseTheSameSidewaysExit) {
  const Scene s = test::small_hopper({"grains.big_mass_fraction=0"});
  const double r = s.small_radius(), W = s.hopper.width_m, dmax = s.max_diameter();
  const BlowUpLimits L = blow_up_limits(s);
  EXPECT_EQ(L.xmin_m, -dmax);
  EXPECT_EQ(L.xmax_m, W + dmax);
  std::vector<std::string> ranges;
  for (const char* engine : kEngines) {
    {  // just outside the wall, within the limit (it does not touch the wall: 0.6 dmax > r)
      auto sim = make_engine(s, engine, 1);
      const std::vector<GrainSpec> g = {{W + 0.6 * dmax, 0.5 * s.hopper.height_m, 0, 0, 0, r, 0}};
      sim->add_grains(g);
      EXPECT_EQ(blow_up_message([&] { sim->advance(0.002); }), "") << engine;
    }
    auto sim = make_engine(s, engine, 1);
    const std::vector<GrainSpec> g = {{W + 1.05 * dmax, 0.5 * s.hopper.height_m, 0, 0, 0, r, 0}};
    sim->add_grains(g);
    const std::string m = blow_up_message([&] { sim->advance(sim->time_step()); });
    ASSERT_FALSE(m.empty()) << engine << ": a grain beyond the sideways limit was not stopped";
    EXPECT_NE(m.find("grain 0 left the hopper sideways"), std::string::npos) << m;
    ranges.push_back(part(m, "allowed", ")"));
  }
  EXPECT_EQ(ranges[0], ranges[1]);
}

// A grain that becomes a runaway inside one advance() is caught at its end by both
// engines, though no periodic check falls inside it (safety.check_interval_s = 1 s):
// free fall from rest reaches 0.098 m/s in 10 ms, above a 0.05 m/s limit.
TEST(SanityRules, RunawayInsideOneAdvanceIsCaughtAtItsEndByBothEngines) {
  Scene s = test::free_scene({{0, 0, 0, 0, 0, 2e-3}}, {}, 9.81);
  s.safety.max_speed_m_s = 0.05;
  s.safety.check_interval_s = 1.0;
  for (const char* engine : kEngines) {
    auto sim = make_engine(s, engine, 1);
    sim->advance(0.004);  // 0.039 m/s: below the limit
    const std::string m = blow_up_message([&] { sim->advance(0.006); });
    EXPECT_NE(m.find("above the runaway limit 0.05 m/s"), std::string::npos) << engine << ": " << m;
    EXPECT_LT(sim->time(), 0.5) << engine;  // no periodic check was due
  }
}

// The kinetic energy from a snapshot is sum over active grains of 1/2 m v^2 + 1/2 I w^2,
// I = m r^2 / 2; a queued (inactive) grain counts nothing, whatever velocity it keeps.
TEST(SnapshotKineticEnergy, EqualsTheAnalyticSumForAKnownState) {
  Snapshot s;
  s.resize(3);
  const double m[] = {2.0, 0.5, 7.0}, r[] = {0.1, 0.2, 0.3}, vx[] = {1.0, -3.0, 5.0}, vy[] = {2.0, 0.5, 5.0},
               w[] = {4.0, -10.0, 9.0};
  for (std::uint32_t k = 0; k < 3; ++k) {
    s.id[k] = k, s.active[k] = k != 2, s.mass[k] = m[k], s.radius[k] = r[k];
    s.vx[k] = vx[k], s.vy[k] = vy[k], s.omega[k] = w[k];
  }
  // 1/2 2 (1 + 4) + 1/4 2 0.01 16 = 5.08; 1/2 0.5 (9 + 0.25) + 1/4 0.5 0.04 100 = 2.8125
  EXPECT_NEAR(kinetic_energy(s), 5.08 + 2.8125, 1e-14);
  s.active[2] = 1;  // + 1/2 7 50 + 1/4 7 0.09 81 = 175 + 12.7575
  EXPECT_NEAR(kinetic_energy(s), 5.08 + 2.8125 + 187.7575, 1e-12);
  // Both engines report it for two grains in free flight (no gravity, far apart).
  const double d = 2e-3, v = 0.3, om = 40;
  const Scene fs = test::free_scene({{-0.01, 0, v, -0.5 * v, om, d}, {0.01, 0.01, 0, 0.25 * v, -om, d}});
  const double mass = disk_mass(fs, 0.5 * d), I = 0.5 * mass * 0.25 * d * d;
  const double ke = 0.5 * mass * (1.25 * v * v + 0.0625 * v * v) + I * om * om;
  for (const char* engine : kEngines) {
    auto sim = make_engine(fs, engine, 1);
    sim->advance(0.001);
    EXPECT_NEAR(sim->kinetic_energy(), ke, 8 * FLT_EPSILON * ke) << engine;  // Box2D keeps floats
  }
}

}  // namespace
