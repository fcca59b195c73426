// Adaptive runs (measure/adaptive_stop.hpp): a run with an error target stops once the
// flow rate's relative error is below it (and not before min_duration_s); an impossible
// target runs to the cap and says so; the transient grows in whole transient_s steps
// up to max_transient_s while the flow is not steady.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/dem_engine.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

TEST(Adaptive, StopsAtTheErrorTargetAndNotBeforeTheMinimum) {
  Scene s = test::small_hopper();
  s.run.duration_s = 1.0, s.run.min_duration_s = 0.2, s.run.target_rel_error = 0.08;
  DemEngine e(s);
  const auto r = run_scene(s, e, RunOptions{});
  const Measurement& a = r.results.measurements.at("adaptive");
  const Estimate& f = r.results.outlet_flow();
  ASSERT_EQ(a.values.at("target_reached"), 1);
  EXPECT_LE(f.stderr_ / f.mean, 0.08);  // the reported error bar is the one the target was met with
  EXPECT_NEAR(a.values.at("rel_error_at_stop"), f.stderr_ / f.mean, 1e-12);
  EXPECT_GE(a.values.at("measured_s"), 0.2 - 1e-9);
  EXPECT_LT(a.values.at("measured_s"), 1.0 - 1e-9);
  EXPECT_NEAR(r.results.timing.measured_sim_s, a.values.at("measured_s"), 1e-9);
  EXPECT_EQ(double(r.results.t_s.size()), std::round(a.values.at("measured_s") / s.run.sample_interval_s));
}

TEST(Adaptive, ImpossibleTargetRunsToTheCapAndSaysSo) {
  Scene s = test::small_hopper();
  s.run.duration_s = 0.3, s.run.min_duration_s = 0.1, s.run.target_rel_error = 1e-9;
  DemEngine e(s);
  const auto r = run_scene(s, e, RunOptions{});
  const Measurement& a = r.results.measurements.at("adaptive");
  EXPECT_EQ(a.values.at("target_reached"), 0);
  EXPECT_EQ(r.results.t_s.size(), std::size_t(std::llround(0.3 / s.run.sample_interval_s)));
}

TEST(Adaptive, TransientGrowsInWholeStepsUpToTheMaximum) {
  Scene s = test::small_hopper();
  s.run.transient_s = 0.02, s.run.max_transient_s = 0.1, s.run.duration_s = 0.05;
  DemEngine e(s);
  const auto r = run_scene(s, e, RunOptions{});
  const Measurement& a = r.results.measurements.at("adaptive");
  const double used = a.values.at("transient_used_s");
  EXPECT_GE(used, 0.02 - 1e-9);
  EXPECT_LE(used, 0.1 + 1e-9);
  EXPECT_NEAR(std::fmod(used + 1e-9, 0.02), 0.0, 2e-9);
  // Not steady means it kept going to the maximum; steady means it stopped early.
  if (a.values.at("transient_steady") == 0) {
    EXPECT_NEAR(used, 0.1, 1e-9);
  }
  // The measured window is as planned whatever the transient did.
  EXPECT_EQ(r.results.t_s.size(), std::size_t(5));
  // A fixed transient (max_transient_s <= transient_s) makes no adaptive observer.
  Scene fixed = test::small_hopper();
  fixed.run.duration_s = 0.02;
  DemEngine f(fixed);
  EXPECT_EQ(run_scene(fixed, f, RunOptions{}).results.measurements.count("adaptive"), 0u);
}
