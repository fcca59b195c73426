// Scene files: defaults, units, and errors that name the file, the key and the limit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/scene_params.hpp"
#include "core/scene_reader.hpp"
#include "run/engines.hpp"
#include "run/state_files.hpp"
#include "tests/temp_dir.hpp"

using namespace hopper;

namespace {
std::string error_of(const std::string& toml, const std::vector<std::string>& ov = {}) {
  try {
    parse_scene(toml, "x.toml", ov);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

using test::TempDir;

std::string read_error(const std::string& path) {
  try {
    read_scene(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kCsvHeader = "x_mm,y_mm,vx_m_s,vy_m_s,omega_rad_s,diameter_mm\n";
constexpr const char* kCsvScene = "[scene]\nkind = \"free\"\ngrains_csv = \"g.csv\"\n[gravity]\ng_m_s2 = 0\n";
}  // namespace

TEST(SceneReader, EmptyFileGivesTheDefaultsTable) {
  const Scene s = parse_scene("", "empty.toml");
  for (const auto& p : scene_params()) EXPECT_DOUBLE_EQ(param_value(p, s), p.def) << p.section << "." << p.key;
  EXPECT_DOUBLE_EQ(s.hopper.width_m, 0.1);  // physics.md §1 defaults, in SI
  EXPECT_DOUBLE_EQ(s.time.dt_s, 1e-6);
  EXPECT_NEAR(s.gravity.effective(), 3.0315, 1e-4);
  for (const auto& p : scene_params()) EXPECT_TRUE(p.def >= p.lo && p.def <= p.hi) << p.key;
}

TEST(SceneReader, UnitsAreConvertedByKey) {
  const Scene s = parse_scene("[hopper]\noutlet_mm = 20\n[time]\ndt_s = 5e-7\n", "x.toml");
  EXPECT_DOUBLE_EQ(s.hopper.outlet_m, 0.02);
  EXPECT_DOUBLE_EQ(s.time.dt_s, 5e-7);
}

TEST(SceneReader, ErrorsNameFileKeyAndLimit) {
  EXPECT_NE(error_of("[hopper]\nwidht_mm = 3\n").find("x.toml: hopper.widht_mm: unknown key"), std::string::npos);
  EXPECT_NE(error_of("[hopperz]\nwidth_mm = 3\n").find("hopperz: unknown table"), std::string::npos);
  EXPECT_NE(error_of("[hopper]\nwidth_mm = \"wide\"\n").find("hopper.width_mm: expected a number"), std::string::npos);
  const auto range = error_of("[material]\npoisson_ratio = 0.7\n");
  EXPECT_NE(range.find("material.poisson_ratio: 0.7 is out of range: allowed range [0, 0.49]"), std::string::npos)
      << range;
  EXPECT_NE(error_of("[contact]\ntangential_stiffness = \"hooke\"\n").find("one of mindlin|paper"), std::string::npos);
  EXPECT_NE(error_of("[measure]\nforce_scalar = \"median\"\n")
                .find("x.toml: measure.force_scalar: 'median' is not one of mean_grain_contact|sum_all_contacts"),
            std::string::npos);
  EXPECT_NE(error_of("[hopper]\nwidth_mm = 50\noutlet_mm = 60\n").find("hopper.outlet_mm: 60 must be smaller"),
            std::string::npos);
  EXPECT_NE(error_of("[fill]\nfill_height_mm = 449\n").find("fill.fill_height_mm"), std::string::npos);
  EXPECT_NE(error_of("[hopper\n").find("TOML parse error"), std::string::npos);
  EXPECT_NE(error_of("[scene]\nkind = \"free\"\n").find("needs at least one [[grain]]"), std::string::npos);
  EXPECT_NE(error_of("", {"hopper.outlet_mm=-1"}).find("--set: hopper.outlet_mm"), std::string::npos);
  EXPECT_NE(error_of("[scene]\nkind = \"free\"\n[[grain]]\nx_mm = 0\ny_mm = 0\ndiameter_mm = 2\n[[grain]]\nx_mm = "
                     "0.5\ny_mm = 0\ndiameter_mm = 2\n")
                .find("overlaps grain[0]"),
            std::string::npos);
}

TEST(SceneReader, OverridesAndCanonicalRoundTrip) {
  const Scene s = parse_scene("[grains]\nbig_mass_fraction = 0.2\n", "x.toml",
                              {"hopper.outlet_mm=20", "contact.tangential_stiffness=paper"});
  EXPECT_DOUBLE_EQ(s.hopper.outlet_m, 0.02);
  EXPECT_EQ(s.contact.tangential_stiffness, TangentialStiffness::paper);
  const Scene r = parse_scene(canonical_toml(s), "canon.toml");
  EXPECT_EQ(canonical_toml(r), canonical_toml(s));
}

// The canonical text reads back to the same doubles, so writing it again gives the same text
// (and hash): also for values in mm that are not exact in m, and for SI values set in code.
TEST(SceneReader, CanonicalTextIsAFixedPointForEveryLength) {
  for (const char* mm : {"0.1", "0.3", "0.7", "1.1", "2.7", "12.3456789", "37.5", "0.123456789012345"}) {
    const Scene s = parse_scene("", "x.toml", {std::string("hopper.thickness_mm=") + mm});
    const Scene r = parse_scene(canonical_toml(s), "canon.toml");
    EXPECT_EQ(r.hopper.thickness_m, s.hopper.thickness_m) << mm;
    EXPECT_EQ(canonical_toml(r), canonical_toml(s)) << mm;
  }
  Scene s = parse_scene("", "x.toml");
  s.hopper.outlet_m = 0.0123456789012345678, s.grains.small_diameter_m = 2.1e-3 * (1 + 1e-15);
  validate_scene(s);
  const Scene r = parse_scene(canonical_toml(s), "canon.toml");
  EXPECT_EQ(r.hopper.outlet_m, s.hopper.outlet_m);
  EXPECT_EQ(r.grains.small_diameter_m, s.grains.small_diameter_m);
  EXPECT_EQ(canonical_toml(r), canonical_toml(s));
  EXPECT_NE(canonical_toml(s).find("width_mm = 100\n"), std::string::npos) << "short decimals where exact";
}

TEST(SceneReader, ShippedScenesAreValid) {
  for (const char* f : {"data/scenes/default.toml", "data/scenes/paper.toml"}) {
    EXPECT_NO_THROW(read_scene(std::string(HOPPER_SOURCE_DIR) + "/" + f)) << f;
  }
}

TEST(SceneReader, SceneFileMustBeAReadableFile) {
  TempDir t;
  const auto dir = t.path.string();
  EXPECT_EQ(read_error(dir), dir + ": is a directory, not a scene file");
  EXPECT_EQ(read_error(dir + "/nope.toml"), dir + "/nope.toml: no such file");
  // Root reads any file, so "unreadable" is a file whose read fails: /proc/self/mem at offset 0.
  EXPECT_NE(read_error("/proc/self/mem").find("/proc/self/mem: cannot read"), std::string::npos);
}

TEST(SceneReader, EmptySceneFileRunsTheDefaultsWithANote) {
  TempDir t;
  const auto empty = t.write("empty.toml", "# only a comment\n");
  testing::internal::CaptureStderr();
  const Scene s = read_scene(empty);
  const std::string note = testing::internal::GetCapturedStderr();
  EXPECT_EQ(note, "note: " + empty + " sets no parameters: running the defaults (the paper scene)\n");
  EXPECT_EQ(canonical_toml(s), canonical_toml(parse_scene("", empty)));
  const auto set = t.write("set.toml", "[hopper]\noutlet_mm = 20\n");
  testing::internal::CaptureStderr();
  read_scene(set);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(SceneReader, ExtendsAppliesTheBaseFirst) {
  TempDir t;
  t.write("base.toml", "[hopper]\nwidth_mm = 80\noutlet_mm = 25\n");
  const Scene s = read_scene(t.write("top.toml", "extends = \"base.toml\"\n[hopper]\noutlet_mm = 20\n"));
  EXPECT_DOUBLE_EQ(s.hopper.width_m, 0.08);
  EXPECT_DOUBLE_EQ(s.hopper.outlet_m, 0.02);
}

TEST(SceneReader, ExtendsNamesAMissingTargetAndRefusesCycles) {
  TempDir t;
  const auto top = t.write("top.toml", "extends = \"sub/missing.toml\"\n");
  EXPECT_EQ(read_error(top), top + ": extends = \"sub/missing.toml\": file not found (resolved to " +
                                 (t.path / "sub/missing.toml").string() + ")");
  std::filesystem::create_directories(t.path / "d");
  const auto dir = t.write("dir.toml", "extends = \"d\"\n");
  EXPECT_NE(read_error(dir).find("extends = \"d\": is a directory, not a scene file"), std::string::npos);
  const auto a = t.write("a.toml", "extends = \"b.toml\"\n");
  const auto b = t.write("b.toml", "extends = \"./a.toml\"\n");
  EXPECT_EQ(read_error(a), b + ": extends = \"./a.toml\": circular (" + a + " -> " + b + " -> " + a + ")");
  const auto self = t.write("self.toml", "extends = \"self.toml\"\n");
  EXPECT_NE(read_error(self).find("circular"), std::string::npos);
  const auto broken = t.write("broken.toml", "[hopper\n");
  const auto uses = t.write("uses.toml", "extends = \"broken.toml\"\n");
  EXPECT_NE(read_error(uses).find(broken + ":1:"), std::string::npos) << read_error(uses);
}

TEST(SceneReader, GrainsCsvIsReadInSiUnits) {
  TempDir t;
  t.write("g.csv", std::string(kCsvHeader) + "1.5,-2,0.25,0,3,2\r\n10, 0 ,0,0,0,+2.4\n\n");
  const Scene s = read_scene(t.write("s.toml", kCsvScene));
  ASSERT_EQ(s.grains_init.size(), 2u);
  EXPECT_DOUBLE_EQ(s.grains_init[0].x_m, 1.5e-3);
  EXPECT_DOUBLE_EQ(s.grains_init[0].y_m, -2e-3);
  EXPECT_DOUBLE_EQ(s.grains_init[0].vx_m_s, 0.25);
  EXPECT_DOUBLE_EQ(s.grains_init[0].omega_rad_s, 3);
  EXPECT_DOUBLE_EQ(s.grains_init[1].diameter_m, 2.4e-3);
}

TEST(SceneReader, GrainsCsvRefusesMalformedRows) {
  TempDir t;
  const auto scene = t.write("s.toml", kCsvScene);
  const std::string csv = (t.path / "g.csv").string();
  const std::string six = "x_mm,y_mm,vx_m_s,vy_m_s,omega_rad_s,diameter_mm";
  const std::pair<std::string, std::string> cases[] = {
      {"0,0,0,0,0,2,7\n", csv + ":2: expected 6 columns (" + six + "), found 7"},
      {"0,0,0,0,2\n", csv + ":2: expected 6 columns (" + six + "), found 5"},
      {"0,0,0,2abc,0,2\n", csv + ":2: column vy_m_s: '2abc' is not a number"},
      {"0,,0,0,0,2\n", csv + ":2: column y_mm: '' is not a number"},
      {"0,nan,0,0,0,2\n", csv + ":2: column y_mm: 'nan' is not a finite number"},
      {"0,0,0,0,-inf,2\n", csv + ":2: column omega_rad_s: '-inf' is not a finite number"},
      {"0,0,0,0,0,1e999\n", csv + ":2: column diameter_mm: '1e999' is not a finite number"},
      {"0,0,0,0,0,0\n", csv + ":2: column diameter_mm: 0 must be > 0"},
      {"0,0,0,0,0,2\n\n5,0,0,0,0,2\n", csv + ":3: empty row"},
  };
  for (const auto& [rows, want] : cases) {
    t.write("g.csv", kCsvHeader + rows);
    const auto got = read_error(scene);
    EXPECT_EQ(got.substr(0, want.size()), want) << rows;
    EXPECT_NE(got.find("scene.grains_csv of " + scene), std::string::npos) << got;
  }
  t.write("g.csv", six + ",extra\n0,0,0,0,0,2\n");
  EXPECT_NE(read_error(scene).find(csv + ":1: the header must be '" + six + "'"), std::string::npos)
      << read_error(scene);
  std::filesystem::remove(csv);
  EXPECT_NE(read_error(scene).find(csv + ": no such file"), std::string::npos) << read_error(scene);
}

// Choices are parsed once into their enums; a name that is not one of them is refused with
// the file, the key and the allowed names.
TEST(SceneReader, TargetQuantityIsParsedIntoItsEnum) {
  const Scene s = parse_scene("[run]\ntarget_quantity = \"key_area.packing_fraction\"\n", "x.toml");
  EXPECT_EQ(s.run.target_quantity, TargetQuantity::key_area_packing_fraction);
  EXPECT_STREQ(target_series(s.run.target_quantity).observer, "key_area");
  EXPECT_STREQ(target_series(s.run.target_quantity).series, "packing_fraction");
  const auto e = error_of("[run]\ntarget_quantity = \"flow\"\n");
  EXPECT_NE(e.find("x.toml: run.target_quantity: 'flow' is not one of outlet_flow.flow_rate|key_area.flow_rate|"
                   "key_area.packing_fraction|key_area.normal_velocity"),
            std::string::npos)
      << e;
  EXPECT_NE(error_of("", {"clog.unclog=shake"}).find("clog.unclog: 'shake' is not one of none|remove_arch|kick"),
            std::string::npos);
  // The table's names are the enum's series, in the enum's order.
  const ParamSpec& p = *find_param("run", "target_quantity");
  for (int i = 0; i <= int(p.hi); ++i) {
    const TargetSeries& t = target_series(static_cast<TargetQuantity>(i));
    EXPECT_EQ(choice_name(p, i), std::string(t.observer) + "." + t.series) << i;
    EXPECT_EQ(choice_index(p, choice_name(p, i)), i);
  }
  EXPECT_EQ(choice_index(p, "outlet_flow"), -1);
}

// Which parameters shape the settled pile is a flag of each in the one table; the fill hash
// leaves out the others. The hash of the tests' scene is the one every committed pile and
// golden carries (computed by the section-name filter this replaced).
TEST(SceneReader, TheFillHashKeepsOnlyWhatShapesThePile) {
  const std::string dir = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";
  const Scene s = read_scene(dir);
  EXPECT_EQ(fill_hash(s, "dem"), "8e03f07fbc9ebfcc14add66600ea0d02a4738ddaa40d8fee2215f9e2bf6c8aab");
  EXPECT_EQ(fill_hash(s, "box2d"), "7c7a727e60bb8fbb7bf9ba5ff33a51f0d2a38f29c94ebcfd52b6458697884655");
  for (const auto& p : scene_params()) {
    const bool after_fill = p.section == "run" || p.section == "clog" || p.section == "measure" ||
                            p.section == "output" || (p.section == "hopper" && p.key == "outlet_mm") ||
                            (p.section == "settle" && p.key == "allow_unsettled");
    EXPECT_EQ(p.shapes_pile, !after_fill) << p.section << "." << p.key;
  }
  EXPECT_FALSE(section_shapes_pile("run"));
  EXPECT_TRUE(section_shapes_pile("hopper"));
  // A change of what may differ between fill and run keeps the hash; of the mixture, not.
  for (const char* same : {"hopper.outlet_mm=10", "run.duration_s=7", "clog.unclog=kick", "measure.fields=false",
                           "settle.allow_unsettled=true",
                           "output.snapshot_interval_s=0.2", "run.target_quantity=key_area.flow_rate"})
    EXPECT_EQ(fill_hash(read_scene(dir, {same}), "dem"), fill_hash(s, "dem")) << same;
  for (const char* other : {"grains.big_mass_fraction=0.2", "scene.seed=2", "time.dt_s=5e-7", "fill.grain_count=100"})
    EXPECT_NE(fill_hash(read_scene(dir, {other}), "dem"), fill_hash(s, "dem")) << other;
}

// Issue 22: counts are integers; a hopper scene needs g* > 0; a key added later leaves the
// canonical TOML (scene sha256, committed results) unchanged at its default.
TEST(SceneReader, CountsRefuseFractions) {
  for (const char* kv : {"run.block_count=2.5", "clog.avalanches=1.5", "fill.grain_count=90.5", "box2d.substeps=1.5",
                         "box2d.velocity_iterations=8.5", "box2d.position_iterations=3.5",
                         "neighbor.sort_interval_builds=2.5", "measure.key_area_sectors=3.5"}) {
    const std::string key = std::string(kv).substr(0, std::string(kv).find('='));
    EXPECT_NE(error_of("", {kv}).find("--set: " + key + ": "), std::string::npos) << kv;
    EXPECT_NE(error_of("", {kv}).find("must be an integer"), std::string::npos) << kv;
    const auto* p = find_param(key.substr(0, key.find('.')), key.substr(key.find('.') + 1));
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->kind, ParamKind::integer) << kv;
  }
  EXPECT_NE(error_of("[run]\nblock_count = 2.5\n").find("x.toml: run.block_count: 2.5 must be an integer"),
            std::string::npos);
  EXPECT_EQ(error_of("[run]\nblock_count = 4\n"), "");
}

TEST(SceneReader, AHopperSceneNeedsGravityInItsPlane) {
  EXPECT_NE(error_of("[gravity]\ntilt_deg = 0\n").find("x.toml: gravity.tilt_deg: 0 must be > 0 in a hopper scene"),
            std::string::npos);
  EXPECT_NE(error_of("", {"gravity.g_m_s2=0"}).find("gravity.g_m_s2: 0 must be > 0"), std::string::npos);
  EXPECT_EQ(error_of("", {"gravity.tilt_deg=0.5"}), "");
  EXPECT_EQ(error_of("[scene]\nkind = \"free\"\n[gravity]\ntilt_deg = 0\n[[grain]]\nx_mm = 0\ny_mm = 0\n"
                     "vx_m_s = 0\nvy_m_s = 0\nomega_rad_s = 0\ndiameter_mm = 2\n"),
            "");  // free scenes may float
}

TEST(SceneReader, AKeyAddedLaterIsNotWrittenAtItsDefault) {
  const Scene s = parse_scene("", "x.toml");
  EXPECT_EQ(canonical_toml(s).find("allow_unsettled"), std::string::npos);
  const Scene t = parse_scene("", "x.toml", {"settle.allow_unsettled=true"});
  EXPECT_NE(canonical_toml(t).find("[settle]\nke_threshold = 0.001\nmax_time_s = 10\ncheck_interval_s = "
                                   "0.005\nallow_unsettled = true\n"),
            std::string::npos) << canonical_toml(t);
  EXPECT_TRUE(parse_scene(canonical_toml(t), "y.toml").settle.allow_unsettled);  // it round-trips
}

TEST(SceneReader, EngineNamesAreOneList) {
  EXPECT_EQ(engine_names(), (std::vector<std::string>{"dem", "box2d"}));
  EXPECT_EQ(engine_list(", "), "dem, box2d");
  for (const auto& e : kEngines) EXPECT_EQ(parse_engine(engine_name(e.engine)), e.engine);
  EXPECT_FALSE(parse_engine("bullet"));
  const Scene s = read_scene(std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml");
  try {
    make_engine(s, std::string("bullet"), 1);
    ADD_FAILURE() << "an unknown engine was made";
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "--engine: 'bullet' is not one of dem, box2d");
  }
  EXPECT_EQ(make_engine(s, Engine::dem, 1)->engine_name(), "dem");
  EXPECT_EQ(make_engine(s, Engine::box2d, 1)->engine_name(), "box2d");
}

// The smallest grain: d_S (1 - polydispersity), or the smallest explicit grain of a free scene.
TEST(SceneReader, SmallestGrainOfAMixture) {
  const Scene s = parse_scene("[grains]\nsmall_diameter_mm = 2\npolydispersity = 0.1\n", "x.toml");
  EXPECT_DOUBLE_EQ(s.min_diameter(), 1.8e-3);
  const Scene f = parse_scene("[scene]\nkind = \"free\"\n[[grain]]\nx_mm = 0\ny_mm = 0\ndiameter_mm = 3\n[[grain]]\n"
                              "x_mm = 10\ny_mm = 0\ndiameter_mm = 1.5\n",
                              "x.toml");
  EXPECT_DOUBLE_EQ(f.min_diameter(), 1.5e-3);
}
