// The structure observer on real piles of both engines (measure/pile_structure.hpp): poured
// piles hold mechanically sensible contacts, size disorder lowers the order, and the
// observer is made only when asked.
#include <gtest/gtest.h>

#include "run/engines.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
Measurement structure_of(const std::string& engine, const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"measure.structure=true"};
  all.insert(all.end(), sets.begin(), sets.end());
  const Scene s = test::small_hopper(all);
  auto sim = make_engine(s, engine, 1);
  const RunOutcome r = run_scene(s, *sim, RunOptions{});
  EXPECT_TRUE(r.results.measurements.count("structure")) << engine;
  return r.results.measurements.at("structure");
}
}  // namespace

TEST(PileStructure, PouredPilesHoldMechanicallySensibleContactsInBothEngines) {
  for (const char* engine : {"dem", "box2d"}) {
    const Measurement m = structure_of(engine, {"run.duration_s=0.1"});
    const auto v = [&](const char* k) { return m.values.at(k); };
    SCOPED_TRACE(engine);
    EXPECT_GT(v("pile_grains"), 30);
    EXPECT_LT(v("pile_psi6_local"), 0.9);  // not a lattice (this narrow pile: about 0.7)
    // A static frictional pile: between the frictional (3) and frictionless (4) isostatic
    // values once rattlers are out, and a rattler adds no contacts.
    EXPECT_GE(v("pile_z_no_rattlers"), 2.9);
    EXPECT_LE(v("pile_z_no_rattlers"), 4.6);
    EXPECT_GE(v("pile_z_no_rattlers"), v("pile_z"));
    EXPECT_LT(v("pile_rattler_fraction"), 0.3);
    // Measured in flow too, in the bulk and in the key area, where the flow dilates the packing.
    EXPECT_TRUE(m.estimates.count("bulk_psi6_local"));
    EXPECT_GT(m.estimates.at("key_area_z").mean, 0);
    EXPECT_LT(m.estimates.at("key_area_z").mean, v("pile_z"));
  }
}

TEST(PileStructure, SizeDisorderFrustratesHexagonalOrder) {
  // Monodisperse disks order (narrow pile: crystalline fraction about 0.55); a size ratio of
  // 1.4 at X_B 0.5 leaves about half of that (measured 0.27).
  const Measurement mono = structure_of("dem", {"grains.size_ratio=1", "run.duration_s=0.02"});
  const Measurement bi = structure_of("dem", {"grains.size_ratio=1.4", "run.duration_s=0.02"});
  EXPECT_GT(mono.values.at("pile_crystalline_fraction"), bi.values.at("pile_crystalline_fraction") + 0.1);
  EXPECT_GT(mono.values.at("pile_psi6_local"), bi.values.at("pile_psi6_local") + 0.05);
  EXPECT_GT(mono.values.at("pile_psi6_global"), bi.values.at("pile_psi6_global"));
}

TEST(PileStructure, NotMadeUnlessAsked) {
  const Scene s = test::small_hopper({"run.duration_s=0.05"});
  auto sim = make_engine(s, "dem", 1);
  EXPECT_FALSE(run_scene(s, *sim, RunOptions{}).results.measurements.count("structure"));
}
