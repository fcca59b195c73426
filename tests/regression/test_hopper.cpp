// A small hopper through the whole protocol: fill, settle, discharge, recycle; the
// stability rules; determinism; the settled pile reused.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/dem_engine.hpp"
#include "core/material.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
std::string tmpdir(const char* name) {
  auto p = std::filesystem::temp_directory_path() / (std::string("hopper_test_") + name);
  std::filesystem::remove_all(p);
  return p.string();
}
}  // namespace

TEST(Hopper, FillsSettlesDischargesAndRecycles) {
  const Scene s = test::small_hopper();
  DemEngine e(s, 1);
  RunOptions opt;
  const RunOutcome r = run_scene(s, e, opt);
  EXPECT_TRUE(r.results.fill.settled);
  EXPECT_NEAR(r.results.fill.mass_fraction_big, s.grains.big_mass_fraction, 0.02);
  // The whole pour went in and no grain was lost or duplicated by recycling.
  EXPECT_EQ(e.grain_count(), std::size_t(r.results.fill.n_small + r.results.fill.n_big));
  Snapshot snap;
  e.snapshot(snap);
  std::vector<std::uint8_t> seen(snap.size(), 0);
  for (auto id : snap.id) seen.at(id)++;
  for (auto c : seen) EXPECT_EQ(c, 1);
  EXPECT_GT(e.stats().recycled, 50u);
  // Recycled grains entered without deep overlaps (the blow-up check would also catch them).
  EXPECT_LT(e.max_overlap_fraction(), 0.05);
  // A bidisperse pile: packing between the random-loose and the hexagonal limit.
  EXPECT_GT(r.results.bulk_packing(), 0.75);
  EXPECT_LT(r.results.bulk_packing(), 0.9069);
  // Flow: positive and steady over the measured window.
  EXPECT_GT(r.results.outlet_flow().mean, 10 * r.results.outlet_flow().stderr_);
  EXPECT_GT(r.results.outlet_flow().mean, 0);
  EXPECT_TRUE(r.results.outlet_flow().steady) << r.results.outlet_flow().first_half << " vs " << r.results.outlet_flow().second_half;
  for (double q : test::flow_series(r)) EXPECT_TRUE(std::isfinite(q));
}

TEST(Hopper, SameSeedAndThreadsGiveBitIdenticalState) {
  Scene s = test::small_hopper();
  s.run.transient_s = 0.02, s.run.duration_s = 0.05;
  DemEngine a(s, 1), b(s, 1);
  RunOptions opt;
  const auto ra = run_scene(s, a, opt);
  const auto rb = run_scene(s, b, opt);
  EXPECT_EQ(test::state_bytes(a), test::state_bytes(b));
  EXPECT_EQ(test::flow_series(ra), test::flow_series(rb));
  Scene s2 = s;
  s2.seed = 2;
  DemEngine d(s2, 1);
  run_scene(s2, d, opt);
  EXPECT_NE(test::state_bytes(a), test::state_bytes(d));
}

TEST(Hopper, ThreadCountDoesNotChangeTheBits) {
  // The gather order is fixed per grain, so 1 and 2 threads give the same state.
  Scene s = test::small_hopper();
  s.fill.fill_height_m = 0.025;  // fewer grains: this test is about the bits, not the flow
  s.run.transient_s = 0.01, s.run.duration_s = 0.02;
  DemEngine a(s, 1), c(s, 2);
  c.set_parallel_min_grains(0);  // really 2 threads, however few grains
  run_scene(s, a, RunOptions{});
  run_scene(s, c, RunOptions{});
  EXPECT_EQ(test::state_bytes(a), test::state_bytes(c));
}

TEST(Hopper, RunFromSavedPileEqualsRunInOneGo) {
  Scene s = test::small_hopper();
  s.run.transient_s = 0.02, s.run.duration_s = 0.05;
  const std::string dir = tmpdir("pile");
  RunOptions fill;
  fill.out_dir = dir;
  fill.fill_only = true;
  DemEngine f(s);
  run_scene(s, f, fill);
  ASSERT_TRUE(std::filesystem::exists(dir + "/pile.bin"));

  DemEngine whole(s);
  const auto rw = run_scene(s, whole, RunOptions{});
  RunOptions from;
  from.pile_in = dir + "/pile.bin";
  DemEngine resumed(s);
  const auto rr = run_scene(s, resumed, from);
  EXPECT_EQ(test::flow_series(rw), test::flow_series(rr));
  EXPECT_EQ(test::state_bytes(whole), test::state_bytes(resumed));
  // Another outlet may start from the same pile; another mixture may not.
  Scene other = s;
  other.hopper.outlet_m = 0.010;
  DemEngine o(other);
  EXPECT_NO_THROW(run_scene(other, o, from));
  Scene mix = s;
  mix.grains.big_mass_fraction = 0.2;
  DemEngine m(mix);
  EXPECT_THROW(run_scene(mix, m, from), InputError);
}

TEST(Stability, TimeStepAboveTheLimitIsRefusedWithTheLimit) {
  Scene s = test::small_hopper();
  const auto st = stability(s);
  ASSERT_TRUE(st.ok);
  s.time.dt_s = 2 * st.dt_limit_s;
  const auto bad = stability(s);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.message.find("time.dt_s"), std::string::npos);
  EXPECT_NE(bad.message.find(fmt::format("{:.4g} s", st.dt_limit_s)), std::string::npos) << bad.message;
  DemEngine e(s);
  EXPECT_THROW(run_scene(s, e, RunOptions{}), SceneError);
  EXPECT_NEAR(st.rayleigh_time_s, 1.5286e-5, 1e-8);  // physics.md §4: about 15 us for the defaults
}

TEST(Stability, ElasticAndFullyDampedExtremesRun) {
  for (double e : {0.0, 1.0}) {
    Scene s = test::small_hopper();
    s.material.restitution = e;
    s.run.transient_s = 0.02, s.run.duration_s = 0.05;
    s.settle.max_time_s = 0.2, s.settle.allow_unsettled = true;  // the extremes are tested here, not settling
    DemEngine eng(s);
    const auto r = run_scene(s, eng, RunOptions{});
    for (double q : test::flow_series(r)) EXPECT_TRUE(std::isfinite(q));
    EXPECT_GT(r.results.outlet_flow().mean, 0) << "e = " << e;
  }
}

TEST(Stability, ExplodingSceneStopsWithDiagnosisAndWritesNoNaN) {
  // Two grains at 20 m/s with dt at 40x the limit: the overlap blows through the cap.
  Scene s = test::free_scene({{-1.5e-3, 0, 10, 0, 0, 2e-3}, {1.5e-3, 0, -10, 0, 0, 2e-3}});
  s.time.dt_s = 40 * stability(s).dt_limit_s;
  s.time.allow_unstable = true;
  s.run.duration_s = 0.01;
  s.run.sample_interval_s = 1e-4;
  s.output.snapshot_interval_s = 1e-4;
  const std::string dir = tmpdir("explode");
  RunOptions opt;
  opt.out_dir = dir;
  DemEngine e(s);
  try {
    run_scene(s, e, opt);
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("step"), std::string::npos) << m;
    EXPECT_NE(m.find("grain 0"), std::string::npos) << m;  // names the grain
    EXPECT_NE(m.find("time step is too large"), std::string::npos) << m;
  }
  for (const auto& f : std::filesystem::recursive_directory_iterator(dir)) {
    std::ifstream in(f.path());
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str().find("nan"), std::string::npos) << f.path();
  }
}

TEST(Hopper, ResumeFromCheckpointsIsBitIdentical) {
  // Interrupt as often as the engine looks at the stop flag (every kStopCheckSteps steps, so
  // inside samples too) and resume each time: the result equals one whole run.
  Scene s = test::small_hopper();
  s.run.transient_s = 0.03, s.run.duration_s = 0.04;
  const std::string dir = tmpdir("resume"), pile = test::pile_for(s, "dem");
  RunOptions whole_opt;
  whole_opt.pile_in = pile;
  DemEngine whole(s);
  const auto rw = run_scene(s, whole, whole_opt);

  volatile std::sig_atomic_t stop = 1;
  RunOptions opt;
  opt.out_dir = dir;
  opt.pile_in = pile;
  opt.stop = &stop;
  opt.write_snapshots = false;
  int interruptions = 0;
  RunOutcome rr;
  for (bool first = true;; first = false) {
    opt.resume = !first;
    DemEngine e(s);
    try {
      rr = run_scene(s, e, opt);
      EXPECT_EQ(test::state_bytes(e), test::state_bytes(whole));
      break;
    } catch (const Interrupted&) {
      ++interruptions;
      ASSERT_LT(interruptions, 2000);
    }
  }
  const std::int64_t steps = std::llround(s.run.sample_interval_s / s.time.dt_s);
  const std::int64_t per_sample = (steps + Simulator::kStopCheckSteps - 1) / Simulator::kStopCheckSteps;
  EXPECT_EQ(interruptions, 7 * per_sample);  // 3 transient + 4 measured samples, each cut into chunks
  EXPECT_EQ(test::flow_series(rr), test::flow_series(rw));
  EXPECT_EQ(rr.results.t_s, rw.results.t_s);
  // A checkpoint of another scene is refused.
  Scene other = s;
  other.run.duration_s = 0.05;
  opt.resume = true;
  DemEngine o(other);
  EXPECT_THROW(run_scene(other, o, opt), InputError);
}
