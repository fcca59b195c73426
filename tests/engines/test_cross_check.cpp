// The cross-check of issue 3: the same small hopper through the same protocol and the same
// measurement code in both engines; the flow rates agree within a measured factor. Each
// engine starts from its own pile of the real pour (test::pile_for: seed 1's are shared
// with the other tests of this binary).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engine/dem_engine.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

TEST(CrossCheck, Box2dAndDemFlowRatesAgreeWithinTheDocumentedFactor) {
  Scene s = test::small_hopper();
  s.run.duration_s = 0.6;
  s.run.block_count = 6;
  double dem = 0, b2 = 0, dem_err = 0, b2_err = 0;
  for (std::uint64_t seed : {1, 2}) {
    s.seed = seed;
    auto d = make_engine(s, "dem", 1);
    auto b = make_engine(s, "box2d", 1);
    RunOptions od, ob;
    od.pile_in = test::pile_for(s, "dem");
    ob.pile_in = test::pile_for(s, "box2d");
    const auto rd = run_scene(s, *d, od);
    const auto rb = run_scene(s, *b, ob);
    EXPECT_EQ(rd.results.grains, rb.results.grains);  // same pour plan
    dem += rd.results.outlet_flow().mean / 2, b2 += rb.results.outlet_flow().mean / 2;
    const double ed = rd.results.outlet_flow().stderr_, eb = rb.results.outlet_flow().stderr_;
    dem_err += ed * ed / 4, b2_err += eb * eb / 4;
  }
  const double ratio = b2 / dem;
  fmt::print("small hopper flow rate: DEM {:.1f} +- {:.1f}, Box2D {:.1f} +- {:.1f} m_S/s, ratio {:.3f}\n", dem,
             std::sqrt(dem_err), b2, std::sqrt(b2_err), ratio);
  // Rigid, frictional disks drain at the same Beverloo scale: documented factor 0.7 to 1.4
  // (docs/box2d.md); measured ratios are within 0.85 to 1.15.
  EXPECT_GT(ratio, 0.7);
  EXPECT_LT(ratio, 1.4);
}
