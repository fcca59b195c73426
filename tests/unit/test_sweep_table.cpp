// The sweep merge's Beverloo groups: runs that differ only in D (and the seed) make one
// fit; another hopper width, or another measurement setting, makes another group. Flow
// rates drawn from Q = C sqrt(g) (D - k d)^1.5 give back the k they were made with. The
// table and the fits come back through their one reader (io/sweep_table_io, io/beverloo_io),
// run paths relative to the table's folder.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/beverloo_io.hpp"
#include "io/sweep_table_io.hpp"
#include "study/sweep_table.hpp"

using namespace hopper;

namespace {
SweepRun run(const std::string& name, double outlet_mm, double width_mm, double q, int seed = 1) {
  SweepRun r;
  r.row.name = name;
  r.row.overrides = {"hopper.outlet_mm=" + std::to_string(outlet_mm), "hopper.width_mm=" + std::to_string(width_mm),
                     "scene.seed=" + std::to_string(seed)};
  r.ok = true;
  auto& e = r.results.measurements["outlet_flow"].estimates["flow_rate"];
  e.mean = q, e.stderr_ = 0.01 * q, e.unit = "m_S/s", e.blocks = 10, e.steady = true;
  return r;
}
}  // namespace

TEST(SweepTable, BeverlooGroupsDifferOnlyInTheOutlet) {
  const auto dir = std::filesystem::temp_directory_path() / "hopper_test_sweep_table";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SweepFile f;
  f.path = (dir / "sweep.toml").string();
  f.scene_path = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";
  f.base = {"grains.big_mass_fraction=0"};
  const double k = 1.5, d = 2e-3, c = 3e5, g = 9.81;
  auto law = [&](double outlet_mm) { return c * std::sqrt(g) * std::pow(outlet_mm * 1e-3 - k * d, 1.5); };
  std::vector<SweepRun> runs;
  for (double D : {8.0, 10.0, 12.0, 14.0}) {
    runs.push_back(run("w24_d" + std::to_string(int(D)), D, 24, law(D), int(D) % 2 + 1));  // two seeds: pooled
    runs.push_back(run("w30_d" + std::to_string(int(D)), D, 30, 1.1 * law(D)));              // another width
  }
  for (auto& r : runs) r.dir = (dir / r.row.name).string();
  const std::string md = merge_sweep(f, dir.string(), runs);
  const auto fits = read_beverloo((dir / "beverloo.json").string());
  ASSERT_EQ(fits.size(), 2u);  // one curve per width, not one of eight points
  for (const auto& fit : fits) {
    EXPECT_EQ(fit.points, 4);
    EXPECT_NEAR(fit.k, k, 1e-6);  // Q x 1.1 changes C, not k
    EXPECT_NEAR(fit.d_mm, 2.0, 1e-12);
    EXPECT_NE(md.find(fmt::format("{:.3f} +- {:.3f}", fit.k, fit.k_err)), std::string::npos) << md;
  }
  EXPECT_NEAR(fits[1].c / fits[0].c, 1.1, 1e-6);  // the groups in the order of their scenes: w24, w30
  // The rows: paths relative to the table (written), resolved against it (read).
  std::ifstream in(dir / "table.json");
  const auto raw = nlohmann::json::parse(in);
  ASSERT_EQ(raw.size(), runs.size());
  EXPECT_EQ(raw[0]["dir"], runs[0].row.name);
  EXPECT_EQ(raw[0]["results"], runs[0].row.name + "/results.json");
  const auto rows = read_sweep_table(dir.string());
  ASSERT_EQ(rows.size(), runs.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].name, runs[i].row.name);
    EXPECT_EQ(rows[i].dir, (dir / runs[i].row.name).string());
    EXPECT_EQ(rows[i].flow, runs[i].results.outlet_flow().mean);  // bit for bit through JSON
    EXPECT_EQ(rows[i].flow_err, runs[i].results.outlet_flow().stderr_);
    EXPECT_TRUE(std::isnan(rows[i].critical_height_mm));  // NaN as null and back
  }
}

// Tables written before run paths were relative (relative to where the sweep ran, or
// absolute) are read: the run inside the table's folder first, by its basename or under
// runs/ (where committed studies keep them), and only then as given.
TEST(SweepTable, OldTablesFindTheirRunsBesideThem) {
  const auto dir = std::filesystem::temp_directory_path() / "hopper_test_sweep_table_old";
  std::filesystem::remove_all(dir);
  for (const char* d : {"t/a", "t/runs/b", "elsewhere/a"}) std::filesystem::create_directories(dir / d);
  const nlohmann::json table = {{{"name", "a"}, {"dir", "out/x/a"}, {"results", "out/x/a/results.json"}},
                                {{"name", "b"}, {"dir", (dir / "gone" / "b").string()}},
                                {{"name", "c"}, {"dir", (dir / "elsewhere" / "a").string()}}};
  std::ofstream(dir / "t" / "table.json") << table.dump();
  const auto rows = read_sweep_table((dir / "t").string());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].dir, (dir / "t" / "a").string());  // its basename under the table
  EXPECT_EQ(rows[0].results, (dir / "t" / "a" / "results.json").string());
  EXPECT_EQ(rows[1].dir, (dir / "t" / "runs" / "b").string());  // under runs/
  EXPECT_EQ(rows[2].dir, (dir / "t" / "a").string());  // inside first, even when the absolute path exists
  std::filesystem::remove_all(dir / "t" / "a");
  EXPECT_EQ(read_sweep_table((dir / "t").string())[2].dir, (dir / "elsewhere" / "a").string());  // then as given
}

// Lower bounds and absent numbers (issue 23.4): H_c at the column top is ">= 147.5", never
// "+- 0" (results written before critical_height_kind said only critical_height_at_top, with
// an error of 0), and every absent number says why, in JSON, CSV and Markdown, not "nan".
TEST(SweepTable, LowerBoundsAndReasonsInsteadOfNan) {
  const auto dir = std::filesystem::temp_directory_path() / "hopper_test_sweep_table_bounds";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SweepFile f;
  f.path = (dir / "sweep.toml").string();
  f.scene_path = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";
  std::vector<SweepRun> runs = {run("top", 10, 24, 500), run("short", 12, 24, 600), run("nocols", 14, 24, 700)};
  auto& old = runs[0].results.measurements["columns"];  // an older results file: at the top, error 0
  old.values = {{"critical_height_mm", 147.5}, {"critical_height_err_mm", 0.0}};
  old.extra["critical_height_at_top"] = true;
  auto& few = runs[1].results.measurements["columns"];  // a crossing without an error bar
  few.values = {{"critical_height_mm", 60.0}, {"critical_height_err_mm", NAN}};
  few.extra = {{"critical_height_kind", "crossing"}, {"critical_height_note", "fewer than 2 blocks gave an H_c: no error bar"}};
  runs[1].results.measurements["outlet_flow"].estimates["flow_rate"].stderr_ = NAN;
  runs[1].results.measurements["outlet_flow"].estimates["flow_rate"].blocks = 0;
  for (auto& r : runs) r.dir = (dir / r.row.name).string();
  const std::string md = merge_sweep(f, dir.string(), runs);
  EXPECT_NE(md.find("| >= 147.5 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("147.5 +- 0"), std::string::npos) << md;
  EXPECT_NE(md.find("60.0 - (fewer than 2 blocks gave an H_c: no error bar)"), std::string::npos) << md;
  EXPECT_NE(md.find("600.0 - (fewer samples than blocks: no error bar)"), std::string::npos) << md;
  EXPECT_NE(md.find("- (not measured (no columns measurement))"), std::string::npos) << md;
  EXPECT_NE(md.find("- (not measured (no key_area measurement))"), std::string::npos) << md;
  EXPECT_EQ(md.find("nan"), std::string::npos) << md;
  std::ifstream csv_in(dir / "table.csv");
  const std::string csv((std::istreambuf_iterator<char>(csv_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(csv.find("nan"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",147.5,,lower_bound,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("critical_height_err_mm: a lower bound: E and B differ up to the top cell"), std::string::npos);
  const auto rows = read_sweep_table(dir.string());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].critical_height_kind, "lower_bound");
  EXPECT_TRUE(std::isnan(rows[0].critical_height_err_mm));  // null in JSON, with its reason
  EXPECT_EQ(rows[0].missing.at("critical_height_err_mm"), "a lower bound: E and B differ up to the top cell");
  EXPECT_EQ(rows[2].critical_height_kind, "none");
  EXPECT_EQ(rows[2].missing.at("critical_height_mm"), "not measured (no columns measurement)");
  EXPECT_EQ(rows[1].missing.at("flow_err"), "fewer samples than blocks: no error bar");
}
