// The whole engine on each SIMD target this CPU runs (engine/pair_kernel.hpp): a short
// discharge of a small hopper gives the same state bits and the same flow on every target
// as on the scalar reference (ARCHITECTURE.md, "Determinism").
#include <gtest/gtest.h>

#include "engine/dem_engine.hpp"
#include "engine/pair_kernel.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

TEST(SimdTargets, EveryTargetRunsTheScalarReferenceBits) {
  Scene s = test::small_hopper();
  s.run.transient_s = 0.01, s.run.duration_s = 0.05;
  select_simd_target("scalar");
  RunOptions opt;
  opt.pile_in = test::pile_for(s, "dem");  // the pour once (kept on disk), then each target discharges it
  DemEngine ref(s, 1);
  const auto rr = run_scene(s, ref, opt);
  const auto ref_bytes = test::state_bytes(ref);
  const auto ref_flow = test::flow_series(rr);
  ASSERT_FALSE(ref_flow.empty());
  for (const std::string& t : simd_targets_available()) {
    if (t == "scalar") continue;
    select_simd_target(t);
    DemEngine e(s, 2);
    e.set_parallel_min_grains(0);  // 2 threads as well: two ranges of the pair list
    const auto r = run_scene(s, e, opt);
    EXPECT_EQ(test::state_bytes(e), ref_bytes) << t;
    EXPECT_EQ(test::flow_series(r), ref_flow) << t;
  }
  select_simd_target("auto");
}
