// The fill protocols of run/pour.cpp on real piles of both engines (physics.md §5): the
// rain (fill.rain_band_mm, fill.drop_height_mm) against today's batches.
#include <gtest/gtest.h>

#include <cmath>

#include "run/engines.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
FillInfo fill_of(const std::string& engine, const std::vector<std::string>& sets) {
  const Scene s = test::small_hopper(sets);
  auto sim = make_engine(s, engine, 1);
  RunOptions o;
  o.fill_only = true;
  return run_scene(s, *sim, o).results.fill;
}
}  // namespace

TEST(FillProtocols, ARainReachesTheFillHeightAtItsRateInBothEngines) {
  const std::vector<std::string> rain = {"fill.rain_band_mm=5", "fill.drop_height_mm=20",
                                         "fill.pour_packing_fraction=0.2"};
  const Scene s = test::small_hopper(rain);
  for (const char* engine : {"dem", "box2d"}) {
    SCOPED_TRACE(engine);
    const FillInfo batches = fill_of(engine, {}), r = fill_of(engine, rain);
    EXPECT_TRUE(r.settled);
    // The same pile height (the pour stops at the fill height either way), so about the same
    // grains.
    EXPECT_NEAR(r.pile_top_m, s.fill.fill_height_m, s.grains.small_diameter_m);
    const double n_b = double(batches.n_small + batches.n_big), n_r = double(r.n_small + r.n_big);
    EXPECT_NEAR(n_r / n_b, 1.0, 0.05);
    // Bands of 5 mm at 0.2 hold a fifth of a layer's grains each, released once the last has
    // fallen its band (about sqrt(2 band / g*) = 57 ms): the rain pours far slower than the
    // batches, which fill the whole free space at 0.45.
    const double band_area = 0.2 * s.hopper.width_m * 5e-3;
    const double grain_area = M_PI * std::pow(0.5 * s.grains.small_diameter_m, 2);
    const double bands = n_r * grain_area / band_area;  // at least this many releases
    EXPECT_GT(r.pour_time_s, 0.5 * bands * std::sqrt(2 * 5e-3 / s.gravity.effective()));
    EXPECT_GT(r.pour_time_s, 3 * batches.pour_time_s);
  }
}
