// Mass conservation through the key area (physics.md §6.2, paper Eq. 5): in steady flow the key
// area's Q (the annulus-averaged flux through arcs above the outlet) equals the outlet flow
// rate counted at y = Hb. The default scene (data/scenes/default.toml), one thread, transient
// 0.3 s and 1.5 s measured: about 60 s of CPU on a loaded 2-core machine (a 1.2 s window is
// not yet steady by the halves test). The full default run (2 s) gave key area 504.3 +- 13.2
// against outlet 501.2 +- 10.4 m_S/s. The paper-size check is a long command, not in CI:
//   build/hopper run data/scenes/paper.toml --out runs/paper_key_area --threads 16 --quiet
// then compare measurements.key_area.estimates.flow_rate with outlet_flow's in results.json.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "core/scene_reader.hpp"
#include "engine/dem_engine.hpp"
#include "measure/observers.hpp"
#include "run/run.hpp"

using namespace hopper;

TEST(KeyAreaFlow, EqualsTheOutletFlowInSteadyFlow) {
  const Scene s = read_scene(std::string(HOPPER_SOURCE_DIR) + "/data/scenes/default.toml",
                             {"run.transient_s=0.3", "run.duration_s=1.5", "output.snapshot_interval_s=0"});
  DemEngine e(s, 1);
  const RunOutcome r = run_scene(s, e, RunOptions{});
  const Estimate& out = r.results.outlet_flow();
  const Estimate& key = r.results.estimate("key_area", "flow_rate");
  ASSERT_TRUE(out.steady);
  ASSERT_GT(out.mean, 100);
  const double diff = key.mean - out.mean, comb = std::hypot(key.stderr_, out.stderr_);
  RecordProperty("outlet_flow", std::to_string(out.mean) + " +- " + std::to_string(out.stderr_));
  RecordProperty("key_area_flow", std::to_string(key.mean) + " +- " + std::to_string(key.stderr_));
  std::printf("outlet %.2f +- %.2f m_S/s, key area %.2f +- %.2f m_S/s, difference %.2f %% (%.2f combined errors)\n",
              out.mean, out.stderr_, key.mean, key.stderr_, 100 * diff / out.mean, diff / comb);
  EXPECT_LT(std::abs(diff), 0.03 * out.mean);
  EXPECT_LT(std::abs(diff), 2 * comb);
  // The key area is dense and moving towards the outlet (paper: phi about 0.8 at D = 30 mm).
  const double phi = r.results.estimate("key_area", "packing_fraction").mean;
  EXPECT_GT(phi, 0.5);
  EXPECT_LT(phi, 0.9069);
  EXPECT_GT(r.results.estimate("key_area", "normal_velocity").mean, 0);

  // Cost: the measurement observers on the final snapshot, against a sample's simulation.
  auto obs = make_observers(s, "");
  Snapshot snap;
  e.snapshot(snap);
  const int reps = 50;
  const auto t0 = std::chrono::steady_clock::now();
  Actions act;
  for (int k = 0; k < reps; ++k)
    for (auto& o : obs)
      if (o->name() == "key_area" || o->name() == "fields" || o->name() == "columns")
        o->observe(Sample{snap, PhaseKind::measure, s.run.sample_interval_s, e, 0, 0}, act);
  const double per_sample = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
  const double sim_per_sample = r.results.timing.measured_wall_s / double(r.results.t_s.size());
  std::printf("observers: %.3g ms per sample, simulation %.3g ms per sample (%.2f %%)\n", per_sample * 1e3,
              sim_per_sample * 1e3, 100 * per_sample / sim_per_sample);
  EXPECT_LT(per_sample, 0.05 * sim_per_sample);
}
