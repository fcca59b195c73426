// The fill's contact material (physics.md §5, fill.friction, fill.restitution;
// run/fill_material.hpp): the pour and the settle with other friction and restitution than
// the flow's, and the switch to the scene's [material] before the outlet opens, in both
// engines.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "box2d_baseline/box2d_engine.hpp"
#include "core/material.hpp"
#include "engine/dem_engine.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"
#include "run/state_files.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
RunOutcome fill_of(const Scene& s, Simulator& sim, const std::string& out_dir = "") {
  RunOptions o;
  o.fill_only = true;
  o.out_dir = out_dir;
  o.write_snapshots = false;
  return run_scene(s, sim, o);
}

// Bitwise: a switched engine must hold exactly what construction computes.
void expect_same_bits(const PairMaterial& a, const PairMaterial& b) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.e_star), std::bit_cast<std::uint64_t>(b.e_star));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.g_star), std::bit_cast<std::uint64_t>(b.g_star));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.st_modulus), std::bit_cast<std::uint64_t>(b.st_modulus));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.damp), std::bit_cast<std::uint64_t>(b.damp));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.mu), std::bit_cast<std::uint64_t>(b.mu));
  EXPECT_EQ(a.clamp_attractive, b.clamp_attractive);
}

// Every Box2D fixture and live contact has these values (walls: mu_w); returns the contacts.
std::size_t expect_box2d_material(const Box2dEngine& e, float mu, float mu_w, float rest) {
  std::size_t contacts = 0, walls = 0;
  for (const auto& m : e.materials_in_use()) {
    EXPECT_EQ(m.friction, m.wall ? mu_w : mu) << (m.contact ? "contact" : "fixture") << (m.wall ? " at a wall" : "");
    EXPECT_EQ(m.restitution, rest) << (m.contact ? "contact" : "fixture");
    contacts += m.contact, walls += m.wall && !m.contact;
  }
  EXPECT_GT(walls, 0u);
  return contacts;
}

// Two grains head-on in a free scene without gravity; returns the grains' x velocities
// after the collision. `switch_to` >= 0: built with restitution 0.5, then switched to it.
std::pair<double, double> head_on(const std::string& engine, double e_built, double switch_to) {
  const double d = 2e-3, v = 0.5;
  Scene s = test::free_scene({{-0.5 * d - 2e-4, 0, 0.5 * v, 0, 0, d}, {0.5 * d + 2e-4, 0, -0.5 * v, 0, 0, d}});
  s.material.restitution = e_built;
  s.time.dt_s = 1e-7;
  s.safety.check_interval_s = 1e-5;
  auto sim = make_engine(s, engine, 1);
  if (switch_to >= 0) sim->set_contact_material(s.material.friction, s.material.wall_friction, switch_to);
  sim->advance(engine == "dem" ? 2e-3 : 4e-3);  // apart again well before
  Snapshot snap;
  sim->snapshot(snap);
  EXPECT_LT(snap.vx[0], 0) << engine << ": no collision";
  return {snap.vx[0], snap.vx[1]};
}
}  // namespace

TEST(FillMaterial, AFrictionlessFillPacksDenserInBothEngines) {
  // Measured (small hopper, seed 1, bulk packing of the settled pile): DEM 0.8184 at the
  // scene's mu 0.5 -> 0.8418 with fill.friction 0 (+0.023); Box2D 0.8060 -> 0.8424 (+0.036).
  for (const char* engine : {"dem", "box2d"}) {
    SCOPED_TRACE(engine);
    const Scene rough = test::small_hopper(), smooth = test::small_hopper({"fill.friction=0"});
    auto a = make_engine(rough, engine, 1), b = make_engine(smooth, engine, 1);
    const double phi_rough = fill_of(rough, *a).results.bulk_packing();
    const double phi_smooth = fill_of(smooth, *b).results.bulk_packing();
    EXPECT_GT(phi_smooth, phi_rough + 0.01);
  }
}

TEST(FillMaterial, TheDemEngineFillsWithTheFillsMaterialAndRunsWithTheScenes) {
  const Scene s = test::small_hopper({"fill.friction=0", "fill.restitution=0.9", "run.transient_s=0.01",
                                      "run.duration_s=0.02", "measure.fields=false"});
  Scene built_fill = s;
  built_fill.material.friction = built_fill.material.wall_friction = 0, built_fill.material.restitution = 0.9;
  const DemEngine fresh(s), fresh_fill(built_fill);
  {
    DemEngine e(s);
    fill_of(s, e);  // the pile is left with the fill's material
    expect_same_bits(e.grain_grain(), fresh_fill.grain_grain());
    expect_same_bits(e.grain_wall(), fresh_fill.grain_wall());
    EXPECT_FALSE(e.friction_on());
  }
  DemEngine e(s);
  run_scene(s, e, RunOptions{});
  expect_same_bits(e.grain_grain(), fresh.grain_grain());
  expect_same_bits(e.grain_wall(), fresh.grain_wall());
  EXPECT_TRUE(e.friction_on());
  // And back: set_contact_material is construction's computation.
  e.set_contact_material(0, 0, 0.9);
  expect_same_bits(e.grain_grain(), fresh_fill.grain_grain());
  e.set_contact_material(s.material.friction, s.material.wall_friction, s.material.restitution);
  expect_same_bits(e.grain_grain(), fresh.grain_grain());
  expect_same_bits(e.grain_wall(), fresh.grain_wall());
}

TEST(FillMaterial, ARunFromAFillMaterialPileSwitchesToTheScenesMaterial) {
  // The pile made with the fill's material, then a run from it: the pile is loaded, then
  // the switch. The engines are built with the scene's values; they are set to the fill's
  // here, as a fill would leave them, to see the run's switch act.
  const Scene s = test::small_hopper({"fill.friction=0", "fill.restitution=0.9", "run.transient_s=0.01",
                                      "run.duration_s=0.02", "measure.fields=false"});
  {
    Box2dEngine e(s);
    e.set_contact_material(0, 0, 0.9);
    RunOptions o;
    o.pile_in = test::pile_for(s, "box2d");
    run_scene(s, e, o);
    EXPECT_GT(expect_box2d_material(e, 0.5f, 0.5f, 0.5f), 10u);  // live contacts included
  }
  {
    DemEngine e(s), fresh(s);
    e.set_contact_material(0, 0, 0.9);
    RunOptions o;
    o.pile_in = test::pile_for(s, "dem");
    run_scene(s, e, o);
    expect_same_bits(e.grain_grain(), fresh.grain_grain());
    expect_same_bits(e.grain_wall(), fresh.grain_wall());
  }
}

TEST(FillMaterial, Box2dSwitchesEveryFixtureAndLiveContact) {
  const Scene s = test::small_hopper({"fill.friction=0.1", "fill.restitution=0.2"});
  Box2dEngine e(s);
  fill_of(s, e);
  EXPECT_GT(expect_box2d_material(e, 0.1f, 0.1f, 0.2f), 10u);  // the pile's contacts carry the fill's
  e.set_contact_material(0.5, 0.3, 0.7);
  EXPECT_GT(expect_box2d_material(e, 0.5f, 0.3f, 0.7f), 10u);
  e.advance(0.01);  // contacts made since: the listener's values
  EXPECT_GT(expect_box2d_material(e, 0.5f, 0.3f, 0.7f), 10u);
}

TEST(FillMaterial, ASwitchedRestitutionIsThatOfAnEngineBuiltWithIt) {
  // DEM: the same bits; Box2D (float, its own solver): within 1 %.
  for (double e : {0.2, 0.9}) {
    const auto built = head_on("dem", e, -1), switched = head_on("dem", 0.5, e);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(built.first), std::bit_cast<std::uint64_t>(switched.first)) << e;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(built.second), std::bit_cast<std::uint64_t>(switched.second)) << e;
    const auto unswitched = head_on("dem", 0.5, -1);
    EXPECT_GT(std::abs(unswitched.first - built.first), 0.05);  // the switch acted
    const auto b_built = head_on("box2d", e, -1), b_switched = head_on("box2d", 0.5, e);
    EXPECT_NEAR(b_switched.first, b_built.first, 0.01 * std::abs(b_built.first)) << e;
    EXPECT_NEAR(b_switched.second, b_built.second, 0.01 * std::abs(b_built.second)) << e;
    EXPECT_NEAR((b_built.second - b_built.first) / 0.5, e, 0.02) << e;  // the engine's e
  }
}

TEST(FillMaterial, ASpringStartsAtZeroWhenFrictionComesOn) {
  // Grain-grain mu 0 beside a wall friction: the engine models springs, held at the cap 0 (a
  // damping remainder); switched to mu 0.5, a pair's history starts at 0, not at that.
  const double d = 2e-3;
  Scene s = test::free_scene({{0, 0, 0, 0, 0, d}, {0.999 * d, 0, 0, 0.3, 0, d}});
  s.material.friction = 0, s.material.wall_friction = 0.5;
  s.time.dt_s = 1e-7;
  DemEngine e(s);
  e.rebuild_lists(false);
  e.compute_forces();
  ASSERT_EQ(e.pairs().xi.size(), 1u);
  EXPECT_NE(e.pairs().xi[0], 0.0);
  e.set_contact_material(0.5, 0.5, s.material.restitution);
  EXPECT_EQ(e.pairs().xi[0], 0.0);
  // A lower cap keeps the spring: the law caps it at the next step (contact_law.hpp).
  e.compute_forces();
  const double xi = e.pairs().xi[0];
  EXPECT_NE(xi, 0.0);
  e.set_contact_material(0.1, 0.1, s.material.restitution);
  EXPECT_EQ(e.pairs().xi[0], xi);
}

TEST(FillMaterial, UnsetKeysLeaveTheFillHashAndThePileAsBefore) {
  const Scene plain = test::small_hopper({"fill.fill_height_mm=20"});
  const Scene named = test::small_hopper({"fill.fill_height_mm=20", "fill.friction=-1", "fill.restitution=-1"});
  const Scene set = test::small_hopper({"fill.fill_height_mm=20", "fill.friction=0.5"});  // mu 0.5 = material's
  for (const char* engine : {"dem", "box2d"}) {
    SCOPED_TRACE(engine);
    EXPECT_EQ(fill_hash(named, engine), fill_hash(plain, engine));
    EXPECT_NE(fill_hash(set, engine), fill_hash(plain, engine));  // a set key is in the hash
    EXPECT_NE(fill_hash(test::small_hopper({"fill.fill_height_mm=20", "fill.restitution=0.5"}), engine),
              fill_hash(plain, engine));
    const test::TempDir t;
    const std::string a = (t.path / engine / "a").string(), b = (t.path / engine / "b").string();
    std::filesystem::create_directories(a), std::filesystem::create_directories(b);
    auto sa = make_engine(plain, engine, 1), sb = make_engine(named, engine, 1);
    fill_of(plain, *sa, a);
    fill_of(named, *sb, b);
    auto bytes = [](const std::string& p) {
      std::ifstream in(p, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string pa = bytes(a + "/pile.bin");
    EXPECT_GT(pa.size(), 1000u);
    EXPECT_EQ(pa, bytes(b + "/pile.bin"));
  }
}

TEST(FillMaterial, ARunFromThePileEqualsTheRunThatMadeItInTheDemEngine) {
  // One process pours with the fill's material, switches at the opening and runs; another
  // loads the pile it would have saved, switches and runs: the same bits (the switch is
  // the same in both, and a frictionless fill leaves no spring history behind).
  const Scene s = test::small_hopper({"fill.friction=0", "fill.restitution=0.9", "run.transient_s=0.02",
                                      "run.duration_s=0.02", "measure.fields=false"});
  const test::TempDir t;
  RunOptions whole_opt;
  whole_opt.out_dir = t.path.string();
  whole_opt.write_snapshots = false;
  DemEngine whole(s);
  run_scene(s, whole, whole_opt);
  RunOptions o;
  o.pile_in = (t.path / "pile.bin").string();
  DemEngine from_pile(s);
  run_scene(s, from_pile, o);
  EXPECT_EQ(test::state_bytes(from_pile), test::state_bytes(whole));
  expect_same_bits(from_pile.grain_grain(), whole.grain_grain());
}
