// One owner per file format (issue 17): every file `hopper` writes is made here by the
// real writer (the real binary on the tests' tiny scenes) and fed to every C++ reader of
// its format, and the values must come back. The files (results.json + fields.bin, the
// sweep table in JSON/CSV/Markdown, beverloo.json, clogging_study.json, verdict.json, a
// pile) stay in BUILD/contract_files/ after the run: the Python readers'
// test (scripts/hopperplot/readers.py) can read the same files. Checkpoints: written and
// resumed bit-identically in tests/regression/test_hopper.cpp (their only reader is the
// run loop's resume); piles and checkpoints have one owner, run/state_files.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "compare/compare_command.hpp"
#include "compare/metrics.hpp"
#include "core/scene_reader.hpp"
#include "io/beverloo_io.hpp"
#include "io/clog_study_io.hpp"
#include "io/fields_io.hpp"
#include "io/json_file.hpp"
#include "io/results_json.hpp"
#include "io/sweep_table_io.hpp"
#include "io/verdict_io.hpp"
#include "measure/beverloo_fit.hpp"
#include "run/engines.hpp"
#include "run/state_files.hpp"

using namespace hopper;
namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::path(HOPPER_BUILD_DIR) / "contract_files";
const std::string kHopper = std::string(HOPPER_BUILD_DIR) + "/hopper";
const std::string kScene = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";

// Runs a shell command, its output into `log`; returns its exit status.
int sh(const std::string& cmd, const fs::path& log) {
  const int rc = std::system(fmt::format("{} > '{}' 2>&1", cmd, log.string()).c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The files, made once per build of the binary: ctest runs each test in a process of its
// own (and side by side), so the first one makes them under a lock and stamps the folder.
void make_files() {
  fs::create_directories(kDir.parent_path());
  const int lock = ::open((kDir.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
  ASSERT_GE(lock, 0);
  ::flock(lock, LOCK_EX);
  std::error_code ec;
  const auto built = fs::last_write_time(fs::read_symlink("/proc/self/exe", ec), ec);
  if (fs::exists(kDir / "done") && fs::last_write_time(kDir / "done") > built &&
      fs::last_write_time(kDir / "done") > fs::last_write_time(kHopper)) {
    ::close(lock);
    return;
  }
  fs::remove_all(kDir);
  fs::create_directories(kDir);
  // The tiny sweep (tests/sweep/tiny.toml: 3 outlets, one pile), long enough for a fit,
  // twice: two real sweeps of the same settings.
  std::ofstream(kDir / "tiny.toml") << fmt::format(
      "scene = \"{}\"\njobs = 2\n[set]\n\"run.transient_s\" = 0.05\n\"run.duration_s\" = 0.2\n"
      "[axes]\n\"hopper.outlet_mm\" = [12, 14, 16]\n",
      kScene);
  for (const char* s : {"s1", "s2"}) {
    const fs::path log = kDir / (std::string(s) + ".log");
    ASSERT_EQ(sh(fmt::format("{} sweep {} --out {} --quiet", kHopper, (kDir / "tiny.toml").string(),
                             (kDir / s).string()),
                 log),
              0)
        << slurp(log);
  }
  // A tiny clogging study: D/d 2 (clogs, one avalanche or more) and 2.5, at most 0.6
  // simulated s, clogs looked for every 0.15 s (tests/regression/test_clogging.cpp's setting).
  ASSERT_EQ(sh(fmt::format("{} clog-study {} --engines dem --mixtures 0 --ratios 2 2.5 --avalanches 2 --cap-s 0.6 "
                           "--set clog.interval_tau=6 --set clog.transient_s=0.03 --jobs 2 --quiet --out {}",
                           kHopper, kScene, (kDir / "clog").string()),
               kDir / "clog.log"),
            0)
      << slurp(kDir / "clog.log");
  std::ofstream(kDir / "done") << "made by test_contract\n";
  ::close(lock);
}

class Contracts : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_NO_FATAL_FAILURE(make_files()); }
  // A folder of this test's own (tests run side by side on the same files).
  static fs::path own(const std::string& name) {
    const fs::path p = kDir / "own" / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) out.push_back(c);
  return out;
}

}  // namespace

// results.json: read, written again, byte for byte the file the run wrote; fields.bin: the
// layout results.json names, values in range.
TEST_F(Contracts, ResultsAndFieldsRoundTrip) {
  const fs::path run = kDir / "s1" / "outlet_mm-12";
  const std::string text = slurp(run / "results.json");
  const Results r = read_results(run.string());
  EXPECT_EQ(to_json(r).dump(1) + "\n", text);
  EXPECT_GT(r.outlet_flow().mean, 0);
  const FieldSet f = read_field_set(r.measurements.at("fields"), run);
  ASSERT_EQ(f.names.size(), 6u);
  EXPECT_EQ(f.names[0], "packing_fraction");
  EXPECT_EQ(fs::file_size(run / "fields.bin"), f.names.size() * std::size_t(f.nx * f.ny) * sizeof(double));
  int filled = 0;
  for (double v : f.arrays[0])
    if (std::isfinite(v) && v > 0) {
      ++filled;
      EXPECT_LE(v, 1.0);
    }
  EXPECT_GT(filled, f.nx * f.ny / 4);  // the pile covers a good part of the grid
}

// The sweep table: the JSON reader gives back each run's own numbers bit for bit and paths
// relative to the table; the CSV and Markdown renderings of the same rows agree with it.
TEST_F(Contracts, SweepTableThreeFormatsOneRowModel) {
  const fs::path s1 = kDir / "s1";
  const auto raw = read_json_file((s1 / "table.json").string(), "t");
  ASSERT_EQ(raw.size(), 3u);
  for (const auto& r : raw) EXPECT_EQ(r["dir"], r["name"]);  // relative to the table's folder
  const auto rows = read_sweep_table(s1.string());
  ASSERT_EQ(rows.size(), 3u);
  std::stringstream csv(slurp(s1 / "table.csv"));
  std::string line;
  std::getline(csv, line);
  const auto head = split(line);
  const std::string md = slurp(s1 / "table.md");
  for (const auto& row : rows) {
    const Results res = read_results(row.results);
    EXPECT_EQ(row.dir, (s1 / row.name).string());
    EXPECT_TRUE(row.ok);
    EXPECT_EQ(row.flow, res.outlet_flow().mean);
    EXPECT_EQ(row.flow_err, res.outlet_flow().stderr_);
    EXPECT_EQ(row.bulk_packing, res.bulk_packing());
    EXPECT_EQ(row.engine, res.engine);
    EXPECT_NEAR(row.outlet_mm, parse_scene(res.scene.resolved_toml, "r").hopper.outlet_m * 1e3, 1e-9);
    ASSERT_TRUE(std::getline(csv, line));
    const auto cells = split(line);
    ASSERT_EQ(cells.size(), head.size()) << line;
    EXPECT_EQ(cells[0], row.name);
    EXPECT_NEAR(std::stod(cells[7]), row.flow, 1e-5 * row.flow) << head[7];
    EXPECT_EQ(cells.back(), row.name) << head.back();
    EXPECT_NE(md.find(fmt::format("| {} | {} | {:g} |", row.name, row.engine, row.outlet_mm)), std::string::npos);
    EXPECT_NE(md.find(fmt::format("{:.1f} +- {:.1f}", row.flow, row.flow_err)), std::string::npos) << md;
  }
}

// beverloo.json: the reader gives back the fit of the table's rows, and table.md shows it.
TEST_F(Contracts, BeverlooFitsFromTheTable) {
  const fs::path s1 = kDir / "s1";
  ASSERT_TRUE(fs::exists(s1 / "beverloo.json")) << slurp(s1 / "table.md");
  const auto fits = read_beverloo((s1 / "beverloo.json").string());
  ASSERT_EQ(fits.size(), 1u);
  const auto& b = fits[0];
  EXPECT_EQ(b.engine, "dem");
  const auto rows = read_sweep_table(s1.string());
  std::vector<BeverlooPoint> pts;
  for (const auto& r : rows) pts.push_back({r.outlet_mm * 1e-3, r.flow, r.flow_err, true, ""});
  const Scene sc = parse_scene(read_results(rows[0].results).scene.resolved_toml, "r");
  const BeverlooFit again = fit_beverloo(pts, sc.gravity.effective(), b.d_mm * 1e-3);
  EXPECT_DOUBLE_EQ(b.c, again.c);
  EXPECT_DOUBLE_EQ(b.k, again.k);
  EXPECT_EQ(b.points, 3);
  EXPECT_NE(slurp(s1 / "table.md").find(fmt::format("{:.3f} +- {:.3f}", b.k, b.k_err)), std::string::npos);
}

// `hopper compare` of two real sweeps with fits: exit 0, C and k of the fit compared.
// verdict.json through its reader holds the same metrics and counts as the terminal.
TEST_F(Contracts, CompareTwoSweepsWithFits) {
  const fs::path dir = own("compare_sweeps"), log = dir / "compare.log";
  ASSERT_EQ(sh(fmt::format("{} compare {} {}", kHopper, (kDir / "s1").string(), (kDir / "s2").string()), log), 0)
      << slurp(log);
  const std::string out = slurp(log);
  // The report in-process, with a plot runner that draws nothing (the figures are not this test's).
  CompareRequest req;
  req.a = (kDir / "s1").string(), req.b = (kDir / "s2").string(), req.report_dir = (dir / "rep").string();
  EXPECT_EQ(run_compare(req, nullptr), 0);
  EXPECT_NE(out.find("beverloo dem X_B"), std::string::npos) << out;
  const VerdictFile v = read_verdict((dir / "rep" / "verdict.json").string());
  EXPECT_TRUE(v.overall_pass);
  EXPECT_EQ(v.a, (kDir / "s1").string());
  int c = 0, k = 0;
  for (const auto& m : v.metrics) {
    if (m.name == "beverloo.C" || m.name == "beverloo.k") {
      ++(m.name == "beverloo.C" ? c : k);
      EXPECT_EQ(m.a, m.b);  // the same sweep run twice: bit-identical fits
      EXPECT_GT(m.err_a, 0);
      EXPECT_EQ(m.verdict, "PASS");
    }
  }
  EXPECT_EQ(c, 1);
  EXPECT_EQ(k, 1);
  EXPECT_EQ(v.pass + v.fail + v.info + v.settings, int(v.metrics.size()));  // settings apart, never judged
  EXPECT_EQ(v.verdict, "PASS");
  EXPECT_NE(out.find(fmt::format("PASS: {} pass, {} fail, {} info", v.pass, v.fail, v.info)), std::string::npos);
  // The same comparison in-process: the reader's numbers are the comparison's.
  const Comparison cmp = compare_paths((kDir / "s1").string(), (kDir / "s2").string());
  ASSERT_EQ(cmp.metrics.size(), v.metrics.size());
  for (std::size_t i = 0; i < cmp.metrics.size(); ++i) {
    EXPECT_EQ(cmp.metrics[i].name, v.metrics[i].name);
    if (std::isfinite(cmp.metrics[i].a)) {
      EXPECT_EQ(cmp.metrics[i].a, v.metrics[i].a);
    }
  }
}

// A sweep folder copied elsewhere (cp -r) compares with the original: its rows are read
// from the copy (paths relative to the table), not from the original folder.
TEST_F(Contracts, CopiedSweepComparesWithTheOriginal) {
  const fs::path dir = own("copied"), copy = dir / "s1_copy";
  fs::copy(kDir / "s1", copy, fs::copy_options::recursive);
  for (const auto& r : read_sweep_table(copy.string())) EXPECT_EQ(fs::path(r.results).parent_path().parent_path(), copy);
  const fs::path log = dir / "compare.log";
  EXPECT_EQ(sh(fmt::format("{} compare {} {}", kHopper, (kDir / "s1").string(), copy.string()), log), 0) << slurp(log);
  // A copy of the copy, its source removed: it needs nothing outside itself.
  fs::copy(copy, dir / "again", fs::copy_options::recursive);
  fs::remove_all(copy);
  EXPECT_EQ(sh(fmt::format("{} compare {} {}", kHopper, (dir / "again").string(), (kDir / "s2").string()), log), 0)
      << slurp(log);
  EXPECT_NE(slurp(log).find("outlet_mm-16/outlet_flow.flow_rate"), std::string::npos) << slurp(log);
}

// results.json copied without its fields.bin: an information line, every other metric judged.
TEST_F(Contracts, ResultsWithoutFieldsBin) {
  const fs::path lone = own("lone");
  fs::copy_file(kDir / "s1" / "outlet_mm-14" / "results.json", lone / "results.json");
  const fs::path log = own("lone_log") / "compare.log";
  ASSERT_EQ(sh(fmt::format("{} compare {} {}", kHopper, (kDir / "s2" / "outlet_mm-14").string(), lone.string()), log),
            0)
      << slurp(log);
  // Notes are wrapped at 120 columns (continuations indented by two) wherever the path
  // puts the breaks: read them unwrapped.
  std::string out;
  {
    const std::string raw = slurp(log);
    for (std::size_t k = 0; k < raw.size(); ++k)
      if (raw.compare(k, 3, "\n  ") == 0)
        out += ' ', k += 2;
      else
        out += raw[k];
  }
  EXPECT_NE(out.find(fmt::format("note: fields.bin missing beside {}: field metrics not compared",
                                 (lone / "results.json").string())),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("fields.packing_fraction"), std::string::npos);
  EXPECT_NE(out.find("outlet_flow.flow_rate"), std::string::npos);
  EXPECT_NE(out.find("PASS"), std::string::npos);
}

// clogging_study.json: engine, X_B and D/d as the runs' own results say; the avalanche
// sizes are the runs'; a copy of the study compares with it.
TEST_F(Contracts, ClogStudyFromItsRuns) {
  const ClogStudyFile st = read_clog_study((kDir / "clog").string());
  ASSERT_EQ(st.rows.size(), 2u);
  EXPECT_FALSE(st.rows[0].avalanche_sizes.empty());  // D/d 2 clogs
  for (const auto& row : st.rows) {
    const Results r = read_results(row.dir);
    EXPECT_EQ(row.engine, r.engine);
    const Scene s = parse_scene(r.scene.resolved_toml, "r");
    EXPECT_EQ(row.big_mass_fraction, s.grains.big_mass_fraction);
    EXPECT_NEAR(row.d_over_dm, s.hopper.outlet_m / s.grains.small_diameter_m, 1e-5);
    EXPECT_EQ(row.avalanche_sizes,
              r.measurements.at("clogging").extra.value("avalanche_sizes", std::vector<std::int64_t>{}));
    EXPECT_EQ(fs::path(row.dir).parent_path(), kDir / "clog");
  }
  const fs::path dir = own("clog"), copy = dir / "clog_copy";
  fs::copy(kDir / "clog", copy, fs::copy_options::recursive);
  // The file rewritten from what was read: byte for byte the study's (dir aside: read resolved).
  ClogStudyFile again = st;
  for (auto& row : again.rows) row.dir = fs::path(row.dir).filename().string();
  write_clog_study((dir / "clogging_study.json").string(), again);
  EXPECT_EQ(slurp(dir / "clogging_study.json"), slurp(kDir / "clog" / "clogging_study.json"));
  const fs::path log = dir / "compare.log";
  EXPECT_EQ(sh(fmt::format("{} compare {} {}", kHopper, (kDir / "clog").string(), copy.string()), log), 0)
      << slurp(log);
  EXPECT_NE(slurp(log).find("clogging."), std::string::npos) << slurp(log);
}

// The committed studies compare with themselves through their old tables (paths under
// out/ where they ran): their runs are found beside the table.
TEST_F(Contracts, CommittedStudiesReadable) {
  const fs::path data = fs::path(HOPPER_SOURCE_DIR) / "data";
  for (const char* study : {"validation", "validation/hc_full"}) {
    const auto rows = read_sweep_table((data / study).string());
    ASSERT_FALSE(rows.empty()) << study;
    for (const auto& r : rows) EXPECT_TRUE(fs::exists(r.results)) << study << ": " << r.results;
  }
  for (const auto& r : read_clog_study((data / "clogging" / "dem_xb0").string()).rows)
    EXPECT_TRUE(fs::exists(fs::path(r.dir) / "results.json")) << r.dir;
  const Comparison c = compare_paths((data / "clogging" / "dem_xb0").string(), (data / "clogging" / "dem_xb0").string());
  EXPECT_FALSE(c.metrics.empty());
}

// The sweep's pile: the one reader (run/state_files) loads the grains the runs' fill reports.
TEST_F(Contracts, PileLoads) {
  const fs::path piles = kDir / "s1" / "piles";
  ASSERT_TRUE(fs::exists(piles));
  const fs::path pile = fs::directory_iterator(piles)->path() / "pile.bin";
  const Results r = read_results((kDir / "s1" / "outlet_mm-12").string());
  const Scene s = parse_scene(r.scene.resolved_toml, "r");
  const auto sim = make_engine(s, r.engine, 1);
  Rng rng(s.seed);
  const FillInfo f = load_pile(pile.string(), s, *sim, rng, false);
  EXPECT_EQ(f.n_small, r.fill.n_small);
  EXPECT_EQ(f.n_big, r.fill.n_big);
  EXPECT_EQ(f.mass_fraction_big, r.fill.mass_fraction_big);
}
