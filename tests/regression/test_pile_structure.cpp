// The structure observer on real piles of both engines (measure/pile_structure.hpp): poured
// piles hold mechanically sensible contacts, size disorder lowers the order, and the
// observer is made only when asked; the psi6_local field in flow and the export of a pile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "interop/structure_export.hpp"
#include "io/fields_io.hpp"
#include "io/results_json.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"
#include "tests/temp_dir.hpp"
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

// The psi6_local field (measure/fields.hpp, physics.md §6.10) of a flowing run: in [0, 1]
// wherever grains were, NaN only where no centre ever was, and its area-weighted mean over
// the pile's bulk region close to the observer's bulk_psi6_local (per sample, the mean over
// the grains in that region: the two weigh the grains differently, cells equally against
// grains equally, hence a tolerance).
// A DEM run of `s` into t (no snapshots): its results and its fields.bin.
static std::pair<Results, FieldSet> run_with_fields(const Scene& s, const test::TempDir& t) {
  auto sim = make_engine(s, "dem", 1);
  RunOptions opt;
  opt.out_dir = t.path.string(), opt.write_snapshots = false;
  Results r = run_scene(s, *sim, opt).results;
  FieldSet f = read_field_set(r.measurements.at("fields"), t.path);
  return {std::move(r), std::move(f)};
}

TEST(PileStructure, Psi6FieldInFlowAgreesWithTheObserversBulkValue) {
  test::TempDir t;
  const auto [r, f] = run_with_fields(test::small_hopper({"measure.structure=true"}), t);
  ASSERT_EQ(f.names.size(), 7u);
  ASSERT_EQ(f.names.back(), "psi6_local");
  const auto& phi = f.arrays[0];
  const auto& psi = f.arrays.back();
  std::size_t filled = 0;
  for (std::size_t c = 0; c < psi.size(); ++c) {
    if (std::isfinite(psi[c])) {
      ++filled;
      EXPECT_GE(psi[c], 0.0) << c;
      EXPECT_LE(psi[c], 1.0 + 1e-12) << c;  // |sum of unit phasers| / n: 1 up to rounding
      EXPECT_GT(phi[c], 0.0) << c;  // a centre in the cell covers part of it
    } else {
      EXPECT_LT(phi[c], 0.35) << c;  // no centre ever: at most the edges of grains next door
    }
  }
  EXPECT_GT(filled, psi.size() / 3);
  const auto region = r.measurements.at("structure").extra.at("region_mm").get<std::vector<double>>();
  double sum = 0, area = 0;
  for (int iy = 0; iy < f.ny; ++iy)
    for (int ix = 0; ix < f.nx; ++ix) {  // the part of each cell inside the region
      const double w = std::max(0.0, std::min(region[2], (ix + 1) * f.cell_mm) - std::max(region[0], ix * f.cell_mm));
      const double h = std::max(0.0, std::min(region[3], (iy + 1) * f.cell_mm) - std::max(region[1], iy * f.cell_mm));
      const double v = psi[std::size_t(iy) * std::size_t(f.nx) + std::size_t(ix)];
      if (w * h > 0 && std::isfinite(v)) sum += w * h * v, area += w * h;
    }
  const double field_mean = sum / area, observer = r.measurements.at("structure").estimates.at("bulk_psi6_local").mean;
  EXPECT_NEAR(field_mean, observer, 0.05);
  RecordProperty("field_mean", std::to_string(field_mean));
  RecordProperty("observer", std::to_string(observer));
  std::printf("psi6 field mean over the bulk region %.4f, observer bulk_psi6_local %.4f\n", field_mean, observer);
}

// Without measure.structure the fields are the six arrays of before (the goldens' bits).
TEST(PileStructure, FieldsWithoutStructureHaveNoPsi6Array) {
  test::TempDir t;
  const auto [r, f] = run_with_fields(test::small_hopper({"run.duration_s=0.05"}), t);
  EXPECT_EQ(f.names.size(), 6u);
  EXPECT_EQ(std::count(f.names.begin(), f.names.end(), "psi6_local"), 0);
  EXPECT_FALSE(r.measurements.at("fields").extra.contains("psi6_definition"));
}

// `hopper export structure` of a fill folder measures the pile.bin the observer measured:
// its summary is the observer's pile_* values, bit for bit.
TEST(PileStructure, ExportOfAFillFolderIsTheObserversPile) {
  test::TempDir t;
  const Scene s = test::small_hopper({"measure.structure=true"});
  auto sim = make_engine(s, "dem", 1);
  RunOptions opt;
  opt.out_dir = t.path.string(), opt.fill_only = true, opt.write_snapshots = false;
  const Results r = run_scene(s, *sim, opt).results;
  write_results((t.path / "fill.json").string(), r);
  const PileSource p = pile_source(t.path.string());
  EXPECT_EQ(p.engine, "dem");
  const StructureSummary m = export_pile_structure(p.scene, p.engine, p.pile, (t.path / kPileStructureCsv).string());
  const Measurement& o = r.measurements.at("structure");
  EXPECT_EQ(double(m.grains), o.values.at("pile_grains"));
  EXPECT_EQ(m.psi6_global, o.values.at("pile_psi6_global"));
  EXPECT_EQ(m.psi6_local, o.values.at("pile_psi6_local"));
  EXPECT_EQ(m.crystalline_fraction, o.values.at("pile_crystalline_fraction"));
  EXPECT_EQ(m.z, o.values.at("pile_z"));
  EXPECT_TRUE(std::filesystem::is_regular_file(t.path / kPileStructureCsv));
}
