// The Box2D baseline (box2d_baseline/, physics.md §7): physics checks in physical units, on the
// tests' small hopper (tests/scenes/small_hopper.toml: W = 24 mm, H = 60 mm, Hb = 8 mm,
// D = 12 mm, about 200 grains) with the differences each test names. Piles come from the
// real pour (run_scene with fill_only, kept by test::pile_for), flow rates and pauses
// from the outlet-flow observer of run_scene.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "box2d_baseline/box2d_engine.hpp"
#include "core/hopper_walls.hpp"
#include "core/material.hpp"
#include "core/scene_reader.hpp"
#include "core/segment_geometry.hpp"
#include "tests/test_util.hpp"

namespace {
using namespace hopper;
using test::total_generation;

std::string at_scale(double length_scale) { return fmt::format("box2d.length_scale={}", length_scale); }

double wall_distance(const Segment& w, double x, double y) {
  const Point c = closest_point(w, x, y);
  return std::hypot(x - c.x, y - c.y);
}

// The settled pile of the small hopper, poured by Box2D at the table's length scale.
Snapshot small_hopper_pile() {
  const Scene s = test::small_hopper();
  Box2dEngine e(s);
  test::load_pile_of(s, e);
  Snapshot p;
  e.snapshot(p);
  return p;
}

// The active grains of a snapshot as a fresh fill (same positions, at rest): one pile
// for engines at other length scales (a pile file holds one scale's Box2D state).
std::vector<GrainSpec> at_rest(const Snapshot& s) {
  std::vector<GrainSpec> g;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.active[i]) g.push_back({s.x[i], s.y[i], 0, 0, 0, s.radius[i], s.species[i]});
  return g;
}

// Box2D integrates gravity with symplectic Euler: v_n = -g n dt, y_n = y0 - g dt^2 n(n+1)/2.
// That differs from the exact y0 - g t^2/2 by g t dt/2 (first order in dt), and the
// float state adds rounding of ~1e-7 of the Box2D coordinates per step.
TEST(Box2dFreeFall, MatchesSymplecticEulerAndParabolaWithinGtDtOver2) {
  for (double scale : {kBox2dMinLengthScale, 300.0, kBox2dMaxLengthScale}) {
    Scene s = test::small_hopper({at_scale(scale)});
    Box2dEngine e(s);
    const double y0 = 55e-3, x0 = 12e-3, omega0 = 3.0;
    const GrainSpec g{x0, y0, 0, 0, omega0, s.small_radius(), 0};
    e.add_grains({&g, 1});
    const double gs = s.gravity.effective(), dt = s.box2d.dt_s;
    const double t_end = 0.15;  // falls 34 mm: stays above the floor at 8 mm
    e.advance(t_end);
    Snapshot snap;
    e.snapshot(snap);
    const double n = double(e.step()), t = e.time();
    ASSERT_NEAR(t, t_end, 0.5 * dt);
    const double y_euler = y0 - gs * dt * dt * n * (n + 1) / 2, y_exact = y0 - 0.5 * gs * t * t;
    EXPECT_NEAR(snap.y[0], y_euler, 1e-5) << "scale " << scale;  // float rounding only
    EXPECT_NEAR(snap.y[0] - y_exact, -0.5 * gs * t * dt, 1e-5) << "scale " << scale;
    EXPECT_LE(std::abs(snap.y[0] - y_exact), 0.5 * gs * t * dt + 1e-5);
    // v += g dt in float: one rounding (<= FLT_EPSILON/2 relative) per step.
    const double v_tol = n * FLT_EPSILON * gs * t;
    EXPECT_NEAR(snap.vy[0], -gs * t, v_tol);
    EXPECT_NEAR(snap.x[0], x0, 1e-9);
    EXPECT_NEAR(snap.omega[0], omega0, 1e-5);  // no torque in free fall
    EXPECT_DOUBLE_EQ(snap.fx[0], 0);
    EXPECT_DOUBLE_EQ(snap.fy[0], 0);
    const double m = disk_mass(s, s.small_radius()), r = s.small_radius();
    EXPECT_DOUBLE_EQ(snap.mass[0], m);
    EXPECT_NEAR(e.kinetic_energy(), 0.5 * m * gs * gs * t * t + 0.25 * m * r * r * omega0 * omega0,
                2 * n * FLT_EPSILON * e.kinetic_energy());
  }
}

// Restitution of a grain dropped on the closed floor: e above Box2D's restitution
// threshold (set in physical units, so the same at every scale), none below it.
TEST(Box2dRestitution, BouncesWithEAboveThresholdAndNotBelowAtEveryScale) {
  for (double scale : {kBox2dMinLengthScale, kBox2dMaxLengthScale}) {
    Scene s = test::small_hopper({at_scale(scale)});
    const double gs = s.gravity.effective(), dt = s.box2d.dt_s, r = s.small_radius(), Hb = s.hopper.baffle_height_m;
    const double v_th = kRestitutionThresholdFroude * std::sqrt(gs * s.grains.small_diameter_m);
    for (double v_impact : {0.25, 0.5 * v_th}) {
      Box2dEngine e(s);
      const double h = v_impact * v_impact / (2 * gs);
      const GrainSpec g{12e-3, Hb + r + h, 0, 0, 0, r, 0};
      e.add_grains({&g, 1});
      Snapshot snap;
      double v_in = 0, v_out = -1e9;
      for (int k = 0; k < int(2 * std::sqrt(2 * h / gs) / dt) + 20; ++k) {
        e.advance(dt);
        e.snapshot(snap);
        v_in = std::min(v_in, snap.vy[0]);
        if (v_in < 0 && snap.vy[0] > v_out) v_out = snap.vy[0];
      }
      if (v_impact > v_th) {
        EXPECT_NEAR(v_out / -v_in, s.material.restitution, 0.02) << "scale " << scale;
      } else {
        EXPECT_LT(v_out, 2 * gs * dt) << "scale " << scale << ": bounced below the threshold";
        EXPECT_NEAR(snap.y[0], Hb + r, 0.02 * r);  // rests on the floor, overlap within Box2D's slop
      }
    }
  }
}

// A free scene (explicit grains, no hopper): the engine creates scene.grains_init,
// and a head-on collision of two equal grains conserves momentum and reverses the
// relative velocity with restitution e.
TEST(Box2dFreeScene, HeadOnCollisionConservesMomentumWithRestitutionE) {
  Scene s = default_scene();
  s.kind = SceneKind::free;
  const double d = s.grains.small_diameter_m, v = 0.2;
  s.grains_init = {{-0.6 * d, 0, v, 0, 0, d}, {0.6 * d, 0, -v, 0, 0, d}};
  Box2dEngine e(s);
  ASSERT_EQ(e.grain_count(), 2u);
  e.set_outlet_open(true);  // no outlet in a free scene: nothing changes
  e.advance(0.01);          // they meet after 0.1 d / v = 1 ms
  Snapshot snap;
  e.snapshot(snap);
  EXPECT_NEAR(snap.vx[0] + snap.vx[1], 0, 1e-6);
  EXPECT_NEAR((snap.vx[1] - snap.vx[0]) / (2 * v), s.material.restitution, 1e-3);
  EXPECT_NEAR(snap.vy[0], snap.vy[1], 1e-9);  // both in the same free fall
  EXPECT_NEAR(snap.vy[0], -s.gravity.effective() * e.time(), 1e-4);
}

// Contact forces, converted from Box2D impulses: a grain resting on the floor feels
// m g* from it; a settled pile's contact forces carry its weight, grain by grain (the
// pile of the real pour, at rest, at both ends of the tested scale range).
TEST(Box2dForces, RestingGrainsCarryTheirWeightInNewtons) {
  const Snapshot pile = small_hopper_pile();
  for (double scale : {kBox2dMinLengthScale, kBox2dMaxLengthScale}) {
    Scene s = test::small_hopper({at_scale(scale)});
    const double gs = s.gravity.effective();
    {
      Box2dEngine e(s);
      const GrainSpec g{12e-3, s.hopper.baffle_height_m + s.small_radius(), 0, 0, 0, s.small_radius(), 0};
      e.add_grains({&g, 1});
      e.advance(0.05);
      Snapshot snap;
      e.snapshot(snap);
      EXPECT_NEAR(snap.fy[0], snap.mass[0] * gs, 1e-4 * snap.mass[0] * gs) << "scale " << scale;
      EXPECT_NEAR(snap.fx[0], 0, 1e-6 * snap.mass[0] * gs);
      EXPECT_NEAR(snap.f_sum[0], snap.mass[0] * gs, 1e-4 * snap.mass[0] * gs);
    }
    Box2dEngine e(s);
    e.add_grains(at_rest(pile));
    // Until it is static: the pile settles into this scale's overlaps.
    const double ke_static = 1e-6 * s.small_mass() * gs * s.grains.small_diameter_m;
    for (int quiet = 0, k = 0; quiet < 5 && k < 300; ++k) {
      e.advance(0.01);
      quiet = e.kinetic_energy() / double(e.grain_count()) < ke_static ? quiet + 1 : 0;
    }
    Snapshot snap;
    e.snapshot(snap);
    double fy = 0, weight = 0, worst = 0, fsum_min = 1e9;
    for (std::size_t i = 0; i < snap.size(); ++i) {
      const double w = snap.mass[i] * gs;
      fy += snap.fy[i], weight += w;
      worst = std::max(worst, std::abs(snap.fy[i] - w) / w);
      fsum_min = std::min(fsum_min, snap.f_sum[i] / w);
    }
    EXPECT_NEAR(fy / weight, 1.0, 0.01) << "scale " << scale;
    EXPECT_LT(worst, 0.01) << "scale " << scale << ": a grain is not in equilibrium";
    EXPECT_GE(fsum_min, 1.0 - 0.01);  // |sum F| <= sum |F|
    EXPECT_LT(e.kinetic_energy() / double(snap.size()), ke_static);
  }
}

// A long discharge at the default parameters: no grain ever tunnels through the
// floor (closed), a baffle or a side wall (open); every crossing of y = Hb is
// through the outlet, by the grain centre at least r/2 from the baffle tips.
// Box2D contacts are not speculative: a contact acts once shapes overlap, so a
// grain penetrates a wall transiently by up to (approach speed) x dt (0.1 r at
// 0.5 m/s and dt = 2e-4 s) before position correction pushes it out; r/2 allows
// for that and still catches a grain going through.
TEST(Box2dWalls, NoTunnellingOverALongDischarge) {
  const Scene s = test::small_hopper();
  Box2dEngine e(s);
  test::load_pile_of(s, e);
  const double Hb = s.hopper.baffle_height_m, W = s.hopper.width_m;
  const double a = 0.5 * (W - s.hopper.outlet_m), b = 0.5 * (W + s.hopper.outlet_m);
  Snapshot snap, prev;
  e.snapshot(snap);
  for (std::size_t i = 0; i < snap.size(); ++i) ASSERT_GE(snap.y[i] - snap.radius[i], Hb - 0.1 * snap.radius[i]);
  // Closed, after 0.2 s more of waiting: still nothing below the floor.
  e.advance(0.2);
  e.snapshot(snap);
  for (std::size_t i = 0; i < snap.size(); ++i) ASSERT_GT(snap.y[i], Hb) << "grain " << i << " below the closed floor";

  e.set_outlet_open(true);
  const auto walls = scene_walls(s, true);
  e.snapshot(prev);
  int crossings = 0;
  double deepest = 0;  // largest wall penetration seen, in radii
  for (int k = 0; k < 3000; ++k) {  // 3 s, a snapshot per millisecond (a grain moves < 1 mm)
    e.advance(1e-3);
    e.snapshot(snap);
    for (std::size_t i = 0; i < snap.size(); ++i) {
      if (!snap.active[i]) continue;
      const double r = snap.radius[i];
      ASSERT_GE(snap.x[i], 0.5 * r) << "grain " << i << " t " << snap.time_s;
      ASSERT_LE(snap.x[i], W - 0.5 * r) << "grain " << i << " t " << snap.time_s;
      for (const auto& w : walls) {
        const double d = wall_distance(w, snap.x[i], snap.y[i]);
        deepest = std::max(deepest, 1 - d / r);
        ASSERT_GT(d, 0.5 * r) << "grain " << i << " inside a wall at t " << snap.time_s;
      }
      if (prev.active[i] && prev.generation[i] == snap.generation[i] && (prev.y[i] - Hb) * (snap.y[i] - Hb) < 0) {
        const double f = (prev.y[i] - Hb) / (prev.y[i] - snap.y[i]);
        const double xc = prev.x[i] + f * (snap.x[i] - prev.x[i]);
        EXPECT_GT(xc, a + 0.5 * r) << "grain " << i << " crossed a baffle at t " << snap.time_s;
        EXPECT_LT(xc, b - 0.5 * r) << "grain " << i << " crossed a baffle at t " << snap.time_s;
        ++crossings;
      }
    }
    std::swap(prev, snap);
  }
  RecordProperty("deepest_wall_penetration_r", std::to_string(deepest));
  RecordProperty("crossings", std::to_string(crossings));
  EXPECT_GT(crossings, 600);  // it did flow: ~280 grains/s (838 crossings measured)
}

// Recycling into a crowded top: the grain count, the mass and the ids are constant,
// every exit is one recycle (generation + 1), queued grains re-enter later, and no
// grain is ever put where it overlaps another (checked at every step).
TEST(Box2dRecycling, KeepsGrainCountAndNeverInsertsOverlapping) {
  // A hexagonal (stable, dense) monodisperse pile whose top row lies r/2 below the
  // re-entry line y = H, so recycled grains find no free spot until the top has sunk
  // by about a diameter: the queue is exercised.
  Scene s = test::small_hopper({"hopper.width_mm=30", "hopper.outlet_mm=18",  // wide: a crystal clogs easily
                                 "hopper.baffle_height_mm=10", "grains.big_mass_fraction=0"});
  const double r = s.small_radius(), pitch = 2.01 * r, row = pitch * std::sqrt(3.0) / 2;
  const int rows = 27;
  s.hopper.height_m = s.hopper.baffle_height_m + r + (rows - 1) * row + 0.5 * r;
  validate_scene(s);
  Box2dEngine e(s);
  std::vector<GrainSpec> fill;
  for (int k = 0; k < rows; ++k)
    for (double x = r + (k % 2) * pitch / 2; x <= s.hopper.width_m - r; x += pitch)
      fill.push_back({x, s.hopper.baffle_height_m + r + k * row, 0, 0, 0, r, 0});
  e.add_grains(fill);
  e.advance(0.1);
  e.set_outlet_open(true);
  const std::size_t n = e.grain_count();
  Snapshot snap, prev;
  e.snapshot(prev);
  double mass0 = 0;
  for (double m : prev.mass) mass0 += m;
  std::size_t max_queue = 0;
  for (int k = 0; k < int(0.6 / s.box2d.dt_s); ++k) {
    e.advance(s.box2d.dt_s);
    e.snapshot(snap);
    ASSERT_EQ(snap.size(), n);
    ASSERT_EQ(e.grain_count(), n);
    std::size_t active = 0;
    double mass = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(snap.id[i], i);
      active += snap.active[i];
      mass += snap.mass[i];
      ASSERT_GE(snap.generation[i], prev.generation[i]);
      ASSERT_LE(snap.generation[i], prev.generation[i] + 1);
      // A grain that just re-entered overlaps nobody (Box2D's slop aside).
      if (snap.active[i] && (!prev.active[i] || snap.generation[i] != prev.generation[i])) {
        ASSERT_GT(snap.y[i], s.hopper.height_m - 2 * s.max_diameter());
        for (std::size_t j = 0; j < n; ++j) {
          if (j == i || !snap.active[j]) continue;
          ASSERT_GT(std::hypot(snap.x[i] - snap.x[j], snap.y[i] - snap.y[j]),
                      (snap.radius[i] + snap.radius[j]) * (1 - 0.02))
                << "grain " << i << " re-entered on top of grain " << j << " at t " << snap.time_s;
        }
      }
    }
    ASSERT_EQ(active + e.queued(), n);
    ASSERT_NEAR(mass, mass0, 1e-12 * mass0);
    ASSERT_EQ(total_generation(snap), e.recycled_total());
    max_queue = std::max(max_queue, e.queued());
    std::swap(prev, snap);
  }
  RecordProperty("recycled", std::to_string(e.recycled_total()));
  RecordProperty("max_queue", std::to_string(max_queue));
  EXPECT_GT(e.recycled_total(), 100u);
  EXPECT_GT(max_queue, 0u) << "the queue was never exercised";
}

// A grain recycled in free fall keeps x and velocity: the teleport adds no impulse
// (disabling the body destroys its contacts; Box2D finds new ones fresh).
TEST(Box2dRecycling, TeleportKeepsFreeFallVelocity) {
  const Scene s = test::small_hopper({"grains.big_mass_fraction=0"});
  Box2dEngine e(s);
  e.set_outlet_open(true);
  const GrainSpec g{12e-3, 40e-3, 0.01, 0, 0, s.small_radius(), 0};
  e.add_grains({&g, 1});
  const double gs = s.gravity.effective();
  Snapshot snap;
  std::uint32_t gen = 0;
  for (int k = 0; k < 400; ++k) {
    e.advance(1e-3);
    e.snapshot(snap);
    EXPECT_NEAR(snap.vy[0], -gs * e.time(), double(e.step()) * FLT_EPSILON * gs * e.time());
    EXPECT_NEAR(snap.vx[0], 0.01, 1e-6);
    EXPECT_NEAR(snap.x[0], 12e-3 + 0.01 * e.time(), 1e-6);
    if (snap.generation[0] != gen) {
      EXPECT_EQ(snap.generation[0], gen + 1);
      EXPECT_GT(snap.y[0], s.hopper.height_m - 0.01);  // now at the top
      gen = snap.generation[0];
    }
  }
  EXPECT_GE(gen, 2u);  // recycled at 0.16 s and again, faster, at 0.26 s
}

// The flow rate in physical units does not depend on length_scale across the
// allowed range (the same pile of the real pour, at rest, in each scale; the flow rate
// from run_scene's outlet-flow observer, 0.3 s of transient, 1.5 s in 10 blocks). The
// overlap in a settled pile, Box2D's b2_linearSlop / (s r), stays below 10 % of a radius.
TEST(Box2dScale, FlowRateIndependentOfLengthScale) {
  const Snapshot pile = small_hopper_pile();
  const std::string dir = (std::filesystem::temp_directory_path() / fmt::format("hopper_b2scale_{}", ::getpid())).string();
  std::filesystem::create_directories(dir);
  std::vector<std::pair<double, Estimate>> flows;
  for (double scale : {kBox2dMinLengthScale, 300.0, kBox2dMaxLengthScale}) {
    const Scene s = test::small_hopper({at_scale(scale), "run.transient_s=0.3", "run.duration_s=1.5", "run.block_count=10"});
    Box2dEngine e(s);
    e.add_grains(at_rest(pile));
    e.advance(0.2);
    Snapshot snap;
    e.snapshot(snap);
    double worst = 0;
    for (std::size_t i = 0; i < snap.size(); ++i)
      for (std::size_t j = i + 1; j < snap.size(); ++j) {
        const double ov = snap.radius[i] + snap.radius[j] - std::hypot(snap.x[i] - snap.x[j], snap.y[i] - snap.y[j]);
        worst = std::max(worst, ov / std::min(snap.radius[i], snap.radius[j]));
      }
    EXPECT_LT(worst, 0.1) << "scale " << scale;
    const std::string path = fmt::format("{}/pile_{}.bin", dir, scale);
    FillInfo settled;  // a pile made here, at rest: a run refuses an unsettled one (issue 22)
    settled.settled = true;
    save_pile(path, s, e, settled, Rng(s.seed));
    RunOptions opt;
    opt.pile_in = path;
    Box2dEngine run(s);
    flows.emplace_back(scale, run_scene(s, run, opt).results.outlet_flow());
  }
  std::filesystem::remove_all(dir);
  const Estimate& ref = flows[1].second;
  for (const auto& [scale, f] : flows) {
    RecordProperty("flow_s" + std::to_string(int(scale)), std::to_string(f.mean));
    const double sigma = std::hypot(f.stderr_, ref.stderr_);
    EXPECT_LT(std::abs(f.mean - ref.mean), std::max(4 * sigma, 0.03 * ref.mean))
        << "scale " << scale << ": " << f.mean << " +- " << f.stderr_ << " m_S/s vs " << ref.mean << " +- "
        << ref.stderr_;
    EXPECT_LT(std::abs(f.mean - ref.mean), 0.12 * ref.mean) << "scale " << scale;
    EXPECT_LT(f.stderr_, 0.1 * f.mean) << "scale " << scale << ": flow not steady";
  }
}

TEST(Box2dScale, RefusesScalesOutsideTheTestedRange) {
  for (double scale : {0.5 * kBox2dMinLengthScale, 2 * kBox2dMaxLengthScale, 10.0, 5000.0}) {
    Scene s = test::small_hopper();
    s.box2d.length_scale = scale;  // past the reader's range: the engine must refuse it too
    try {
      Box2dEngine e(s);
      ADD_FAILURE() << "scale " << scale << " accepted";
    } catch (const SceneError& ex) {
      EXPECT_NE(std::string(ex.what()).find("box2d.length_scale"), std::string::npos) << ex.what();
    }
  }
  for (double scale : {kBox2dMinLengthScale, kBox2dMaxLengthScale}) {
    const Scene s = test::small_hopper({at_scale(scale)});
    EXPECT_NO_THROW(make_box2d_engine(s));
  }
  // Inside the range but with a step so long that Box2D's translation cap would
  // slow falling grains: refused, naming the cap.
  Scene s = default_scene();
  s.box2d.length_scale = kBox2dMaxLengthScale;
  s.box2d.dt_s = 2e-3;
  EXPECT_THROW(Box2dEngine{s}, SceneError);
  s.box2d.substeps = 8;
  EXPECT_NO_THROW(Box2dEngine{s});
}

// Clogging (physics.md §6.6), from run_scene's outlet-flow series (one sample per 10 ms): a
// small outlet, D/d = 3, jams: within 2 s of opening there is a long interval
// (20 sqrt(d/g*) = 0.5 s) with no grain leaving; a large one, D/d = 10, flows without
// a pause of even a tenth of that. Monodisperse, d = 2 mm, each from its own pour.
TEST(Box2dClogging, SmallOutletClogsLargeOneDoesNot) {
  // The longest silence at the outlet of a run from its own pour, in seconds.
  auto longest_pause_s = [](const Scene& s) {
    RunOptions opt;
    opt.pile_in = test::pile_for(s, "box2d");
    Box2dEngine e(s);
    const RunOutcome r = run_scene(s, e, opt);
    return test::longest_pause_s(test::flow_series(r), s.run.sample_interval_s);
  };
  const Scene small = test::small_hopper({"hopper.outlet_mm=6", "grains.big_mass_fraction=0", "run.transient_s=0",
                                          "run.duration_s=2.0"});
  const Scene large = test::small_hopper({"hopper.width_mm=40", "hopper.outlet_mm=20", "grains.big_mass_fraction=0",
                                          "run.transient_s=0.2", "run.duration_s=1.5"});
  const double unit = std::sqrt(small.grains.small_diameter_m / small.gravity.effective());
  const double small_pause = longest_pause_s(small), large_pause = longest_pause_s(large);
  RecordProperty("small_outlet_longest_pause_s", std::to_string(small_pause));
  RecordProperty("large_outlet_longest_pause_s", std::to_string(large_pause));
  EXPECT_GE(small_pause, 20 * unit);  // jammed within 1.5 s of opening
  EXPECT_LT(large_pause, 2 * unit);
}

// save_state/load_state: the loaded engine has the same grains bit for bit (Box2D
// floats), generations, queue, step and outlet; it then continues close to the
// original (not identically: Box2D's warm-start impulses cannot be restored).
TEST(Box2dState, RoundTripRestoresGrainsQueueAndTime) {
  const Scene s = test::small_hopper();
  Box2dEngine e(s);
  test::load_pile_of(s, e);
  e.set_outlet_open(true);
  e.advance(0.4);
  std::stringstream buf;
  e.save_state(buf);
  Box2dEngine f(s);
  f.load_state(buf);
  Snapshot a, b;
  e.snapshot(a);
  f.snapshot(b);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_TRUE(b.outlet_open);
  EXPECT_EQ(f.queued(), e.queued());
  EXPECT_EQ(f.recycled_total(), e.recycled_total());
  EXPECT_GT(total_generation(a), 0u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.x[i], b.x[i]);
    EXPECT_EQ(a.y[i], b.y[i]);
    EXPECT_EQ(a.vx[i], b.vx[i]);
    EXPECT_EQ(a.vy[i], b.vy[i]);
    EXPECT_EQ(a.omega[i], b.omega[i]);
    EXPECT_EQ(a.generation[i], b.generation[i]);
    EXPECT_EQ(a.active[i], b.active[i]);
    EXPECT_EQ(a.mass[i], b.mass[i]);
    EXPECT_EQ(a.species[i], b.species[i]);
  }
  EXPECT_DOUBLE_EQ(e.kinetic_energy(), f.kinetic_energy());
  e.advance(0.002);
  f.advance(0.002);
  e.snapshot(a);
  f.snapshot(b);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]));
  EXPECT_LT(worst, 0.2 * s.small_radius());

  std::stringstream bad("NOTSTATE........");
  EXPECT_THROW(f.load_state(bad), std::runtime_error);
  Scene other = s;
  other.box2d.length_scale =
      s.box2d.length_scale == kBox2dMinLengthScale ? kBox2dMaxLengthScale : kBox2dMinLengthScale;
  Box2dEngine g(other);
  std::stringstream buf2;
  e.save_state(buf2);
  EXPECT_THROW(g.load_state(buf2), std::runtime_error);  // saved at another scale
}

// Blow-up detection names the step and the grain.
TEST(Box2dSafety, GrainLeavingSidewaysStopsTheRunNamingStepAndGrain) {
  const Scene s = test::small_hopper({"grains.big_mass_fraction=0"});
  Box2dEngine e(s);
  // Grain 1 is thrown up past the wall top (H = 60 mm) and over the right wall.
  std::vector<GrainSpec> g{{10e-3, 50e-3, 0, 0, 0, s.small_radius(), 0},
                           {18e-3, 58e-3, 0.5, 2.0, 0, s.small_radius(), 0}};
  e.add_grains(g);
  try {
    e.advance(0.2);
    FAIL() << "no error";
  } catch (const SimulationError& ex) {
    const std::string m = ex.what();
    EXPECT_NE(m.find("grain 1 "), std::string::npos) << m;
    EXPECT_NE(m.find("step "), std::string::npos) << m;
    EXPECT_NE(m.find("sideways"), std::string::npos) << m;
  }
  // Non-finite input is refused before Box2D sees it (its asserts would abort).
  Box2dEngine f(s);
  const GrainSpec nan{12e-3, 50e-3, std::nan(""), 0, 0, s.small_radius(), 0};
  EXPECT_THROW(f.add_grains({&nan, 1}), std::invalid_argument);
  // Overlapping insertion is refused.
  Box2dEngine h(s);
  std::vector<GrainSpec> two{{12e-3, 50e-3, 0, 0, 0, s.small_radius(), 0}, {12.5e-3, 50e-3, 0, 0, 0, s.small_radius(), 0}};
  EXPECT_THROW(h.add_grains(two), std::invalid_argument);
}

}  // namespace
