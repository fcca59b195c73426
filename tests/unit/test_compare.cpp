// `hopper compare` below the command line: metrics found in hand-made results with known
// differences (so z, chi^2, RMS and relative differences have exact answers), the glob
// and tolerance-file rules, verdicts, sweeps, the report files and the exit codes.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "compare/compare_command.hpp"
#include "compare/metrics.hpp"
#include "compare/provenance_diff.hpp"
#include "compare/report.hpp"
#include "compare/sweep_tables.hpp"
#include "compare/tolerances.hpp"
#include "core/input_error.hpp"
#include "io/beverloo_io.hpp"
#include "io/results_json.hpp"
#include "io/sweep_table_io.hpp"
#include "tests/temp_dir.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

Estimate estimate(double mean, double se, int blocks = 11) {
  Estimate e;
  e.mean = mean, e.stderr_ = se, e.blocks = blocks, e.unit = "m_S/s";
  return e;
}

Results hand_made(double flow = 500, double packing = 0.81) {
  Results r;
  r.engine = "dem", r.version = "0.1.0", r.git = "test", r.seed = 1, r.threads = 1;
  r.scene = {"hand", "hopper", "sha-1", "fill-1", "[scene]\n"};
  r.grains = 150;
  r.t_s = {0.51, 0.52, 0.53};
  r.timing.measured_sim_s = 2.0;
  auto& of = r.measurements["outlet_flow"];
  of.estimates["flow_rate"] = estimate(flow, 10);
  of.series["flow_rate"] = {"m_S/s", {flow - 5, flow, flow + 5}};
  of.values["clogged"] = 0;
  r.measurements["bulk_packing"].values["packing_fraction"] = packing;
  Profile p{"theta", "deg", "m/s", {30, 90, 150}, {0.1, 0.3, 0.1}, {0.01, 0.01, 0.01}};
  r.measurements["key_area"].profiles["normal_velocity"] = p;
  return r;
}

const Metric& find(const Comparison& c, const std::string& name) {
  for (const auto& m : c.metrics)
    if (m.name == name) return m;
  throw std::runtime_error("no metric " + name);
}

std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// --- metrics ----------------------------------------------------------------------------

TEST(CompareMetrics, EstimateWelchOnKnownDifference) {
  const Metric m = compare_estimate("outlet_flow.flow_rate", estimate(10, 1), estimate(13, 1));
  EXPECT_DOUBLE_EQ(m.difference, -3);
  EXPECT_DOUBLE_EQ(m.difference_err, std::sqrt(2.0));
  EXPECT_NEAR(m.z, 3 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.relative, 3.0 / 13.0, 1e-15);
  // dof = blocks - 1 = 10 per side, Welch-Satterthwaite 20 for equal errors: t_20 tail.
  EXPECT_NEAR(m.p_value, 0.0466, 5e-4);
  EXPECT_EQ(m.unit, "m_S/s");
}

TEST(CompareMetrics, IdenticalEstimatesDifferByExactlyZero) {
  const Metric m = compare_estimate("x.y", estimate(508.25, 9.5), estimate(508.25, 9.5));
  EXPECT_EQ(m.difference, 0.0);
  EXPECT_EQ(m.z, 0.0);
  EXPECT_EQ(m.relative, 0.0);
  EXPECT_DOUBLE_EQ(m.p_value, 1.0);
  // No error bars at all: equal is z 0, unequal is infinitely far.
  EXPECT_EQ(compare_estimate("x.y", estimate(1, 0), estimate(1, 0)).z, 0.0);
  EXPECT_TRUE(std::isinf(compare_estimate("x.y", estimate(1, 0), estimate(2, 0)).z));
}

TEST(CompareMetrics, NanOnOneSideIsAMismatchOnBothOnlyInformation) {
  const Metric one = compare_estimate("x.y", estimate(NAN, NAN), estimate(5, 1));
  EXPECT_TRUE(one.mismatch);
  EXPECT_NE(one.not_compared.find("NaN in A only"), std::string::npos);
  const Metric both = compare_value("x.y", NAN, NAN);
  EXPECT_FALSE(both.mismatch);
  EXPECT_EQ(both.not_compared, "NaN in both");
}

TEST(CompareMetrics, ValueRelativeDifferenceIsSymmetric) {
  EXPECT_NEAR(compare_value("a.b", 0.8, 0.84).relative, 0.04 / 0.84, 1e-15);
  EXPECT_EQ(compare_value("a.b", 0.84, 0.8).relative, compare_value("a.b", 0.8, 0.84).relative);
  EXPECT_EQ(compare_value("a.b", 0, 0).relative, 0.0);
  EXPECT_DOUBLE_EQ(relative_difference(-1, 1), 2.0);  // bounded by 2
}

TEST(CompareMetrics, ProfileChi2AndWorstPoint) {
  const Profile a{"theta", "deg", "m/s", {1, 2, 3}, {1, 2, 3}, {1, 1, 1}};
  const Profile b{"theta", "deg", "m/s", {1, 2, 3}, {1, 2, 5}, {0, 0, 0}};
  const Metric m = compare_profile("key_area.normal_velocity", a, b);
  ASSERT_TRUE(m.not_compared.empty());
  // chi^2 = (3 - 5)^2 / 1 = 4 over 3 points; worst point the last, pull -2.
  EXPECT_NEAR(m.p_value, 0.2615, 1e-4);
  EXPECT_DOUBLE_EQ(m.z, 2);
  EXPECT_DOUBLE_EQ(m.a, 3);
  EXPECT_DOUBLE_EQ(m.b, 5);
  EXPECT_DOUBLE_EQ(m.max_abs, 2);
  EXPECT_DOUBLE_EQ(m.relative, 2.0 / 5.0);  // over the profile's scale, max |value| = 5
  Profile shifted = b;
  shifted.x = {1, 2, 4};
  EXPECT_NE(compare_profile("k.p", a, shifted).not_compared.find("x grids differ"), std::string::npos);
}

TEST(CompareMetrics, RunsShareOnlyWhatBothHave) {
  Results a = hand_made(), b = hand_made(520, 0.80);
  a.measurements["only_a"].values["n"] = 1;
  b.measurements["outlet_flow"].values["mass_out_kg"] = 1.0;  // B only: not a metric
  Comparison c;
  compare_runs({a, "."}, {b, "."}, "", c);
  std::vector<std::string> names;
  for (const auto& m : c.metrics) names.push_back(m.name);
  EXPECT_EQ(names, (std::vector<std::string>{"bulk_packing.packing_fraction", "key_area.normal_velocity",
                                             "outlet_flow.flow_rate", "outlet_flow.clogged",
                                             "outlet_flow.flow_rate.series"}));
  EXPECT_NEAR(find(c, "outlet_flow.flow_rate").z, 20 / std::sqrt(200.0), 1e-12);
  EXPECT_NEAR(find(c, "bulk_packing.packing_fraction").difference, 0.01, 1e-15);
  ASSERT_EQ(c.notes.size(), 1u);
  EXPECT_NE(c.notes[0].find("only_a (A only)"), std::string::npos);
  ASSERT_EQ(c.series.size(), 1u);  // drawn, not judged
  EXPECT_EQ(c.profiles.size(), 1u);
  bool seeds_listed = false;
  for (const auto& p : c.provenance) seeds_listed = seeds_listed || (p.what == "seed" && p.equal);
  EXPECT_TRUE(seeds_listed);
  EXPECT_EQ(default_tolerance_set(c), "regression");
}

TEST(CompareMetrics, DefaultToleranceSetFollowsEnginesAndScene) {
  Results a = hand_made(), b = hand_made();
  Comparison same, box, dt;
  compare_runs({a, "."}, {b, "."}, "", same);
  b.engine = "box2d";
  compare_runs({a, "."}, {b, "."}, "", box);
  b.engine = "dem", b.scene.sha256 = "sha-2";
  compare_runs({a, "."}, {b, "."}, "", dt);
  EXPECT_EQ(default_tolerance_set(same), "regression");
  EXPECT_EQ(default_tolerance_set(box), "dem_vs_box2d");
  EXPECT_EQ(default_tolerance_set(dt), "timestep");
}

void write_fields(const fs::path& dir, Results& r, const std::vector<std::vector<double>>& arrays, int nx, int ny,
                  double cell_mm = 2) {
  auto& f = r.measurements["fields"];
  f.extra = {{"file", "fields.bin"}, {"nx", nx}, {"ny", ny}, {"x0_mm", 0.0}, {"y0_mm", 0.0}, {"cell_mm", cell_mm},
             {"arrays", {"packing_fraction", "packing_fraction_stderr"}}};
  std::ofstream out(dir / "fields.bin", std::ios::binary);
  for (const auto& a : arrays) out.write(reinterpret_cast<const char*>(a.data()), std::streamsize(a.size() * 8));
}

TEST(CompareMetrics, FieldsFromTheSidecarFile) {
  TempDir t;
  fs::create_directories(t.path / "a"), fs::create_directories(t.path / "b");
  Results a = hand_made(), b = hand_made();
  // 3 x 2 grid; B differs by +0.3 in cell (ix 2, iy 1) and is empty (NaN) in cell (0, 0).
  write_fields(t.path / "a", a, {{0.8, 0.8, 0.8, 0.8, 0.8, 0.8}, {0.1, 0.1, 0.1, 0.1, 0.1, 0.1}}, 3, 2);
  write_fields(t.path / "b", b, {{NAN, 0.8, 0.8, 0.8, 0.8, 1.1}, {0.1, 0.1, 0.1, 0.1, 0.1, 0.1}}, 3, 2);
  Comparison c;
  compare_runs({a, t.path / "a"}, {b, t.path / "b"}, "", c);
  const Metric& m = find(c, "fields.packing_fraction");
  ASSERT_TRUE(m.not_compared.empty()) << m.not_compared;
  EXPECT_NEAR(m.rms, 0.3 / std::sqrt(5.0), 1e-12);  // 5 cells compared
  EXPECT_NEAR(m.max_abs, 0.3, 1e-12);
  EXPECT_NE(m.test.find("cell (2, 1)"), std::string::npos) << m.test;
  EXPECT_NEAR(m.z, 0.3 / std::sqrt(0.02), 1e-9);  // chi^2 through the error map
  ASSERT_EQ(c.fields.size(), 2u);  // and the error map itself
  EXPECT_EQ(c.fields[0].nx, 3);

  // Another grid: not compared; a truncated file: bad input naming it.
  Results g = b;
  g.measurements["fields"].extra["cell_mm"] = 4.0;
  Comparison c2;
  compare_runs({a, t.path / "a"}, {g, t.path / "b"}, "", c2);
  EXPECT_NE(find(c2, "fields.packing_fraction").not_compared.find("grids differ"), std::string::npos);
  fs::resize_file(t.path / "b" / "fields.bin", 40);
  const std::string err = input_error([&] { read_field_set(b.measurements["fields"], t.path / "b"); });
  EXPECT_NE(err.find("fields.bin: 40 bytes, expected 96"), std::string::npos) << err;
  // A results.json copied without its fields.bin: a note, and no field metric.
  fs::remove(t.path / "b" / "fields.bin");
  Comparison c3;
  compare_runs({a, t.path / "a"}, {b, t.path / "b"}, "", c3);
  ASSERT_EQ(c3.notes.size(), 1u);
  EXPECT_NE(c3.notes[0].find("fields.bin missing beside " + (t.path / "b" / "results.json").string() +
                             ": field metrics not compared"),
            std::string::npos)
      << c3.notes[0];
  EXPECT_THROW(find(c3, "fields.packing_fraction"), std::runtime_error);
  EXPECT_EQ(find(c3, "outlet_flow.flow_rate").difference, 0.0);  // the rest compared
}

// Force maps of two per-grain scalars (measure/fields.hpp, issue 18) are not one quantity: not
// compared, with a note; results before issue 18 name no scalar and summed every contact.
TEST(CompareMetrics, ForceMapsOfDifferentScalarsAreNotCompared) {
  TempDir t;
  fs::create_directories(t.path / "a"), fs::create_directories(t.path / "b");
  Results a = hand_made(), b = hand_made();
  const std::vector<std::vector<double>> maps = {{0.8, 0.8}, {0.1, 0.1}, {12, 30}};
  for (auto* r : {&a, &b}) {
    write_fields(t.path / (r == &a ? "a" : "b"), *r, maps, 2, 1);
    r->measurements["fields"].extra["arrays"] = {"packing_fraction", "packing_fraction_stderr", "force_mS_gstar"};
  }
  a.measurements["fields"].extra["force_scalar"] = "mean_grain_contact";  // B: an older file, no key
  Comparison c;
  compare_runs({a, t.path / "a"}, {b, t.path / "b"}, "", c);
  EXPECT_EQ(find(c, "fields.force_mS_gstar").not_compared,
            "different force scalars (mean_grain_contact against sum_all_contacts)");
  EXPECT_TRUE(find(c, "fields.packing_fraction").not_compared.empty());  // the rest compared
  ASSERT_EQ(c.notes.size(), 1u);
  EXPECT_NE(c.notes[0].find("A's force map is mean_grain_contact, B's sum_all_contacts"), std::string::npos)
      << c.notes[0];
  b.measurements["fields"].extra["force_scalar"] = "mean_grain_contact";
  Comparison same;
  compare_runs({a, t.path / "a"}, {b, t.path / "b"}, "", same);
  EXPECT_TRUE(find(same, "fields.force_mS_gstar").not_compared.empty());
  EXPECT_TRUE(same.notes.empty());
}

TEST(CompareMetrics, AvalancheSizesKsAndMeans) {
  Results a = hand_made(), b = hand_made(), c_ = hand_made();
  const nlohmann::json small = {3, 5, 2, 8, 4, 6, 3, 5, 7, 4, 2, 6};
  nlohmann::json large = nlohmann::json::array();
  for (int s : small) large.push_back(s + 20);
  a.measurements["clogging"].extra["avalanche_sizes"] = small;
  b.measurements["clogging"].extra["avalanche_sizes"] = small;
  c_.measurements["clogging"].extra["avalanche_sizes"] = large;
  Comparison same, far;
  compare_runs({a, "."}, {b, "."}, "", same);
  compare_runs({a, "."}, {c_, "."}, "", far);
  EXPECT_EQ(find(same, "clogging.avalanche_sizes").difference, 0.0);  // D
  EXPECT_DOUBLE_EQ(find(same, "clogging.avalanche_sizes").p_value, 1.0);
  EXPECT_EQ(find(same, "clogging.avalanche_sizes.mean").difference, 0.0);
  EXPECT_DOUBLE_EQ(find(far, "clogging.avalanche_sizes").difference, 1.0);  // disjoint: D = 1
  EXPECT_LT(find(far, "clogging.avalanche_sizes").p_value, 1e-5);
  EXPECT_DOUBLE_EQ(find(far, "clogging.avalanche_sizes.mean").difference, -20);
  EXPECT_EQ(far.sizes.size(), 1u);
  c_.measurements["clogging"].extra["avalanche_sizes"] = {1, -2, 3};
  const std::string err = input_error([&] {
    Comparison x;
    compare_runs({a, "."}, {c_, "."}, "", x);
  });
  EXPECT_NE(err.find("avalanche_sizes holds -2 (allowed: integers >= 0)"), std::string::npos) << err;
}

// --- globs and tolerance files ---------------------------------------------------------

TEST(CompareTolerances, GlobMatching) {
  EXPECT_TRUE(glob_match("*", "outlet_flow.flow_rate"));
  EXPECT_TRUE(glob_match("outlet_flow.flow_rate", "outlet_flow.flow_rate"));
  EXPECT_FALSE(glob_match("outlet_flow.flow_rate", "outlet_flow.flow_rate_kg_per_s"));
  EXPECT_TRUE(glob_match("key_area.*", "key_area.normal_velocity"));
  EXPECT_FALSE(glob_match("key_area.*", "outlet_flow.flow_rate"));
  EXPECT_TRUE(glob_match("*force*", "fields.force_mS_gstar"));
  EXPECT_TRUE(glob_match("columns.vy_?", "columns.vy_B"));
  EXPECT_FALSE(glob_match("columns.vy_?", "columns.vy_BB"));
  EXPECT_TRUE(glob_match("columns.vy_[A-C]", "columns.vy_B"));
  EXPECT_FALSE(glob_match("columns.vy_[!A-C]", "columns.vy_B"));
  EXPECT_TRUE(glob_match("*.*_err*", "bulk_packing.packing_fraction_err"));
  EXPECT_TRUE(glob_match("a*b*c", "axxbyyc"));
  EXPECT_FALSE(glob_match("a*b*c", "axxbyy"));
  EXPECT_EQ(glob_problem("*"), "");
  EXPECT_EQ(glob_problem("key_area.[a-z]*"), "");
  EXPECT_NE(glob_problem(""), "");
  EXPECT_NE(glob_problem("key_area.[abc").find("unclosed '['"), std::string::npos);
  EXPECT_NE(glob_problem("outlet_flow").find("matches no metric"), std::string::npos);
  EXPECT_NE(glob_problem("a. b").find("blank"), std::string::npos);
}

std::string tol_error(const std::string& text) {
  return input_error([&] { parse_tolerances(text, "t.toml"); });
}

TEST(CompareTolerances, BadFilesNameTheKeyAndTheAllowedValues) {
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nmax_zz = 3\n")
                .find("t.toml: rule[1].max_zz: unknown key (allowed: match, kind, max_z"),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nmax_z = \"3\"\n").find("t.toml: rule[1].max_z: expected a number"),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = 3\nmax_z = 3\n").find("rule[1].match: expected a string"), std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"[x\"\nmax_z = 3\n").find("rule[1].match: '[x': unclosed"),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nmin_p = 2\n").find("rule[1].min_p: 2 is out of range: [0, 1]"),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nmax_rel = -1\n").find("out of range: a number >= 0"),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nmax_z = 3\nrequire = \"some\"\n")
                .find("rule[1].require: 'some' is not \"all\" or \"any\""),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nmax_z = 3\nkind = \"scalar\"\n")
                .find("'scalar' is not one of estimate, value, profile, field, distribution, rate"),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmax_z = 3\n").find("rule[1].match: missing"), std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\n").find("sets no limit"), std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nignore = true\nmax_z = 1\n").find("ignore = true takes no limits"),
            std::string::npos);
  EXPECT_NE(tol_error("[[rule]]\nmatch = \"*\"\nkind = \"value\"\nmax_z = 1\n")
                .find("none of its limits applies to a value"),
            std::string::npos);
  EXPECT_NE(tol_error("tolerance = 1\n[[rule]]\nmatch = \"*\"\nmax_z = 3\n")
                .find("t.toml: tolerance: unknown key (allowed: description, rule)"),
            std::string::npos);
  EXPECT_NE(tol_error("description = \"x\"\n").find("t.toml: rule: missing"), std::string::npos);
  EXPECT_NE(tol_error("[[rule]\n").find("t.toml:1:"), std::string::npos);  // TOML syntax: line and column
  EXPECT_NE(input_error([] { read_tolerances("/nonexistent/t.toml"); }).find("/nonexistent/t.toml: no such"),
            std::string::npos);
}

TEST(CompareTolerances, FirstApplicableRuleWins) {
  const ToleranceSet set = parse_tolerances(R"(
[[rule]]
match = "*force*"
ignore = true
[[rule]]
match = "outlet_flow.flow_rate"
max_rel = 0.25
[[rule]]
match = "*"
max_z = 3
[[rule]]
match = "*"
kind = "value"
max_abs = 0.05
)",
                                            "t.toml");
  Metric flow = compare_estimate("outlet_flow.flow_rate", estimate(500, 10), estimate(450, 10));
  Metric other = compare_estimate("key_area.flow_rate", estimate(500, 10), estimate(450, 10));
  Metric force = compare_value("fields.force_mS_gstar", 1, 5);
  Metric packing = compare_value("bulk_packing.packing_fraction", 0.80, 0.84);
  for (Metric* m : {&flow, &other, &force, &packing}) judge(*m, set);
  EXPECT_EQ(flow.rule, "outlet_flow.flow_rate");
  EXPECT_EQ(flow.verdict, Verdict::pass);  // 10 % < 25 %, though |z| = 3.5
  EXPECT_EQ(other.rule, "*");
  EXPECT_EQ(other.verdict, Verdict::fail);  // |z| 3.54 > 3
  EXPECT_NE(other.reason.find("|z| 3.54 > 3"), std::string::npos) << other.reason;
  EXPECT_EQ(force.verdict, Verdict::info);
  EXPECT_EQ(packing.rule, "*");  // max_z does not apply to a value: the next rule does
  EXPECT_EQ(packing.verdict, Verdict::pass);
  Metric none = compare_value("x.y", 1, 2);
  judge(none, parse_tolerances("[[rule]]\nmatch = \"a.*\"\nmax_rel = 1\n", "t.toml"));
  EXPECT_EQ(none.verdict, Verdict::info);
  EXPECT_EQ(none.reason, "no rule applies");
}

TEST(CompareTolerances, AllOrAnyAndMismatches) {
  const ToleranceSet all = parse_tolerances("[[rule]]\nmatch = \"*\"\nmax_z = 3\nmax_rel = 0.02\n", "t.toml");
  const ToleranceSet any =
      parse_tolerances("[[rule]]\nmatch = \"*\"\nmax_z = 3\nmax_rel = 0.02\nrequire = \"any\"\n", "t.toml");
  // 1 % apart but 7 sigma (tiny error bars): fails "all", passes "any".
  Metric m = compare_estimate("a.b", estimate(100, 0.1), estimate(101, 0.1));
  judge(m, all);
  EXPECT_EQ(m.verdict, Verdict::fail);
  judge(m, any);
  EXPECT_EQ(m.verdict, Verdict::pass);
  EXPECT_NE(m.reason.find(" or "), std::string::npos);
  Metric nan_one = compare_estimate("a.b", estimate(NAN, NAN), estimate(5, 1));
  judge(nan_one, any);
  EXPECT_EQ(nan_one.verdict, Verdict::fail);
  Metric nan_both = compare_value("a.b", NAN, NAN);
  judge(nan_both, any);
  EXPECT_EQ(nan_both.verdict, Verdict::info);
}

TEST(CompareTolerances, ShippedSetsParseAndJudgeAsDocumented) {
  const std::string dir = std::string(HOPPER_SOURCE_DIR) + "/data/tolerances/";
  const ToleranceSet reg = read_tolerances(dir + "regression.toml");
  const ToleranceSet box = read_tolerances(dir + "dem_vs_box2d.toml");
  const ToleranceSet dt = read_tolerances(dir + "timestep.toml");
  EXPECT_EQ(tolerance_file("timestep"), dir + "timestep.toml");
  // Regression: identical runs pass everything; a plain value moved by 1e-6 fails.
  Comparison same;
  compare_runs({hand_made(), "."}, {hand_made(), "."}, "", same);
  apply_tolerances(same.metrics, reg);
  for (const auto& m : same.metrics) {
    // Series are information in every set but identical.toml.
    EXPECT_EQ(m.verdict, m.kind == MetricKind::series ? Verdict::info : Verdict::pass) << m.name << ": " << m.reason;
    EXPECT_EQ(m.difference, 0.0) << m.name;
  }
  // Identical: the same runs pass every metric, series included; one sample moved fails.
  const ToleranceSet ident = read_tolerances(dir + "identical.toml");
  apply_tolerances(same.metrics, ident);
  for (const auto& m : same.metrics) EXPECT_EQ(m.verdict, Verdict::pass) << m.name << ": " << m.reason;
  Metric sr = compare_series("outlet_flow.flow_rate.series", {0.1, 0.2}, {500, 510}, {0.1, 0.2},
                             {500, std::nextafter(510.0, 600.0)});
  judge(sr, ident);
  EXPECT_EQ(sr.verdict, Verdict::fail) << sr.reason;
  judge(sr, reg);
  EXPECT_EQ(sr.verdict, Verdict::info);
  // Series on other sample times (another start): identical.toml fails them, regression shows them.
  Metric shifted = compare_series("outlet_flow.flow_rate.series", {0.1, 0.2}, {500, 510}, {0.2, 0.3}, {500, 510});
  EXPECT_NE(shifted.not_compared.find("sample times differ"), std::string::npos);
  EXPECT_EQ(shifted.a, 505);
  judge(shifted, ident);
  EXPECT_EQ(shifted.verdict, Verdict::fail);
  judge(shifted, reg);
  EXPECT_EQ(shifted.verdict, Verdict::info);
  Metric v = compare_value("bulk_packing.packing_fraction", 0.81, 0.81 * (1 + 1e-6));
  judge(v, reg);
  EXPECT_EQ(v.verdict, Verdict::fail);
  // DEM vs Box2D: the README's 508 +- 10 against 493 +- 13 passes; 30 % apart fails;
  // packing 0.81 against 0.85 passes (0.05 absolute); forces are ignored.
  Metric flow = compare_estimate("outlet_flow.flow_rate", estimate(508, 10), estimate(493, 13));
  Metric slow = compare_estimate("outlet_flow.flow_rate", estimate(508, 10), estimate(350, 13));
  Metric pack = compare_value("bulk_packing.packing_fraction", 0.81, 0.85);
  Metric force = compare_value("fields.force_mS_gstar", 1, 9);
  for (Metric* m : {&flow, &slow, &pack, &force}) judge(*m, box);
  EXPECT_EQ(flow.verdict, Verdict::pass);
  EXPECT_EQ(slow.verdict, Verdict::fail);
  EXPECT_EQ(pack.verdict, Verdict::pass);
  EXPECT_EQ(force.verdict, Verdict::info);
  // Time step: 3 % apart within 1.5 sigma passes (|z| < 3), 3 % apart at 6 sigma fails.
  Metric noisy = compare_estimate("outlet_flow.flow_rate", estimate(500, 10), estimate(515, 10));
  Metric sharp = compare_estimate("outlet_flow.flow_rate", estimate(500, 2.5), estimate(515, 2.5));
  judge(noisy, dt), judge(sharp, dt);
  EXPECT_EQ(noisy.verdict, Verdict::pass);
  EXPECT_EQ(sharp.verdict, Verdict::fail);
}

// --- sweeps, reports, exit codes ----------------------------------------------------------

void write_run(const fs::path& dir, const Results& r) {
  fs::create_directories(dir);
  write_results((dir / "results.json").string(), r);
}

TEST(CompareSweeps, RowsMatchedByNameAndBeverloo) {
  TempDir t;
  for (const char* side : {"A", "B"}) {
    const fs::path s = t.path / side;
    write_run(s / "D10", hand_made(300));
    write_run(s / "D14", hand_made(side == std::string("A") ? 500 : 560));
    nlohmann::json table = {{{"name", "D10"}, {"dir", "D10"}, {"results", "D10/results.json"}},
                            {{"name", "D14"}, {"dir", "D14"}}};
    if (side == std::string("B")) table.push_back({{"name", "D20"}, {"dir", "D10"}});
    std::ofstream(s / "table.json") << table.dump();
    const double c = side == std::string("A") ? 0.58 : 0.64;
    BeverlooFitRecord fit;  // the format the sweep merge writes (io/beverloo_io.hpp)
    fit.engine = "dem", fit.x_b = 0, fit.size_ratio = 1.2, fit.d_mm = 2;
    fit.c = c, fit.c_err = 0.02, fit.k = 1.5, fit.k_err = 0.1;
    write_beverloo((s / "beverloo.json").string(), {fit});
  }
  ASSERT_TRUE(is_sweep_dir((t.path / "A").string()));
  const Comparison c = compare_paths((t.path / "A").string(), (t.path / "B").string());
  int d14 = 0;
  for (const auto& m : c.metrics)
    if (m.row == "D14" && m.name == "outlet_flow.flow_rate") {
      ++d14;
      EXPECT_DOUBLE_EQ(m.difference, -60);
    }
  EXPECT_EQ(d14, 1);
  EXPECT_NEAR(find(c, "beverloo.C").z, 0.06 / std::sqrt(0.0008), 1e-9);
  EXPECT_EQ(find(c, "beverloo.C").row, "beverloo dem X_B 0 gamma 1.2 d 2 mm");
  EXPECT_EQ(find(c, "beverloo.k").difference, 0.0);
  ASSERT_EQ(c.notes.size(), 2u);
  EXPECT_NE(c.notes[0].find("row D20: in B"), std::string::npos);
  EXPECT_NE(c.notes[1].find("sweeps of one pile per point: Q compared with each run's block error"), std::string::npos);
  // A sweep against a single run is refused, naming the sweep.
  const std::string err =
      input_error([&] { compare_paths((t.path / "A").string(), (t.path / "A" / "D10").string()); });
  EXPECT_NE(err.find("cannot be compared with the single run"), std::string::npos) << err;
}

// Sweeps with replicas: each point's pooled Q is compared with its pooled error (not the
// runs' block errors), and the test line says which error each side used.
TEST(CompareSweeps, ReplicaPointsUseThePooledError) {
  TempDir t;
  for (const char* side : {"A", "B"}) {
    const fs::path s = t.path / side;
    const bool a = side == std::string("A");
    std::vector<SweepTableRow> rows;
    for (int r = 0; r < 3; ++r) {
      SweepTableRow w;
      w.name = fmt::format("D14_r{}", r), w.dir = w.name, w.results = w.name + "/results.json";
      w.ok = w.steady = true, w.engine = "dem", w.point = "D14", w.replica = r;
      w.flow = (a ? 500 : 560) + 10.0 * (r - 1), w.flow_err = 2;
      w.point_flow.replicas = 3, w.point_flow.mean = a ? 500 : 560, w.point_flow.err = a ? 10 : 20;
      w.point_flow.se_between = w.point_flow.err, w.point_flow.block_err = 2;
      w.point_flow.error_used = kErrorBetween;
      w.point_key_area_flow = w.point_flow;
      if (!a) w.point_key_area_flow.err = 0.5, w.point_key_area_flow.error_used = kErrorBlockFloor;
      rows.push_back(w);
      write_run(s / w.name, hand_made(w.flow));
    }
    std::ofstream(s / "table.json") << sweep_table_json(rows);
    BeverlooFitRecord fit;
    fit.engine = "dem", fit.x_b = 0, fit.size_ratio = 1.2, fit.d_mm = 2;
    fit.c = 0.58, fit.c_err = 0.02, fit.k = 1.5, fit.k_err = 0.1;
    fit.error_used = a ? "between_replicas x 4" : "block_one_pile x 4";
    write_beverloo((s / "beverloo.json").string(), {fit});
  }
  const Comparison c = compare_paths((t.path / "A").string(), (t.path / "B").string());
  const Metric& q = find(c, "point.flow_rate");
  EXPECT_EQ(q.row, "point D14");
  EXPECT_DOUBLE_EQ(q.err_a, 10);  // the pooled error, not the block error 2
  EXPECT_DOUBLE_EQ(q.err_b, 20);
  EXPECT_NEAR(q.z, 60 / std::sqrt(500.0), 1e-9);
  EXPECT_NE(q.test.find("pooled errors: A between_replicas (3 piles), B between_replicas (3 piles)"),
            std::string::npos) << q.test;
  const Metric& k = find(c, "point.key_area_flow_rate");
  EXPECT_NE(k.test.find("B block_floor (3 piles)"), std::string::npos) << k.test;
  EXPECT_TRUE(std::any_of(c.notes.begin(), c.notes.end(), [](const std::string& n) {
    return n.find("1 sweep points: pooled Q compared with each point's pooled error (docs/physics.md §6.11); "
                  "A: between_replicas x 1; B: between_replicas x 1") != std::string::npos;
  }));
  EXPECT_NE(find(c, "beverloo.k").test.find("fit weights: A between_replicas x 4, B block_one_pile x 4"),
            std::string::npos) << find(c, "beverloo.k").test;
  int runs = 0;  // the replicas themselves, replica r against replica r
  for (const auto& m : c.metrics) runs += m.name == "outlet_flow.flow_rate";
  EXPECT_EQ(runs, 3);
}

// Sweeps of 2 replicas whose single replicas differ far beyond their block errors (replica r
// of A against replica r of B: 20 m_S/s at block errors 2, z = 7) while the points' pooled Q
// agree (500 +- 10 both): the replica runs are information (their reason names the point
// and what they alone would say), the pooled points judge, the comparison PASSes. The same
// runs as a sweep of one pile per point (each run its own point): judged, FAIL.
TEST(CompareSweeps, ReplicaRunsAreInformationThePooledPointJudges) {
  for (const bool replicas : {true, false}) {
    TempDir t;
    for (const char* side : {"A", "B"}) {
      const fs::path s = t.path / side;
      const bool a = side == std::string("A");
      std::vector<SweepTableRow> rows;
      for (int r = 0; r < 2; ++r) {
        SweepTableRow w;
        w.name = replicas ? fmt::format("D14_r{}", r) : fmt::format("D14_{}", r);
        w.dir = w.name, w.results = w.name + "/results.json";
        w.ok = w.steady = true, w.engine = "dem", w.point = replicas ? "D14" : w.name, w.replica = replicas ? r : 0;
        w.flow = (a == (r == 0)) ? 490 : 510, w.flow_err = 2;
        rows.push_back(w);
        Results res = hand_made(w.flow);
        res.measurements["outlet_flow"].estimates["flow_rate"].stderr_ = 2;
        write_run(s / w.name, res);
      }
      for (auto& w : rows) {
        if (replicas) {
          w.point_flow.replicas = 2, w.point_flow.mean = 500, w.point_flow.err = w.point_flow.se_between = 10;
          w.point_flow.block_err = 2, w.point_flow.error_used = kErrorBetween;
        } else {
          w.point_flow = one_pile_pool(w.flow, w.flow_err);
        }
      }
      std::ofstream(s / "table.json") << sweep_table_json(rows);
    }
    Comparison c = compare_paths((t.path / "A").string(), (t.path / "B").string());
    apply_tolerances(c.metrics, parse_tolerances("[[rule]]\nmatch = \"*\"\nmax_z = 3\n", "t"));
    int runs = 0;
    for (const auto& m : c.metrics) {
      if (m.name != "outlet_flow.flow_rate") continue;
      ++runs;
      EXPECT_NEAR(m.z, 20 / std::sqrt(8.0), 1e-9);
      if (replicas) {
        EXPECT_EQ(m.verdict, Verdict::info) << m.row;
        EXPECT_EQ(m.replica_of, "D14");
        EXPECT_TRUE(m.reason.starts_with("replica of point D14, the point's pooled metrics judge: alone FAIL (|z| 7.07 > 3)"))
            << m.reason;
      } else {
        EXPECT_EQ(m.verdict, Verdict::fail) << m.row;
        EXPECT_TRUE(m.replica_of.empty());
      }
    }
    EXPECT_EQ(runs, 2);
    const bool note = std::any_of(c.notes.begin(), c.notes.end(), [](const std::string& n) {
      return n.starts_with("2 replica runs: their flow rates (each with its own block error) are information only");
    });
    EXPECT_EQ(note, replicas);
    if (replicas) {
      const Metric& q = find(c, "point.flow_rate");
      EXPECT_EQ(q.verdict, Verdict::pass);
      EXPECT_DOUBLE_EQ(q.z, 0);
      // A replica run's flow rates are information; its other metrics (no pooled version)
      // are judged run against run as before.
      int other_judged = 0;
      for (const auto& m : c.metrics) {
        if (m.row == "point D14" || m.setting) continue;
        const bool flow = m.name.starts_with("outlet_flow.flow_rate") || m.name.starts_with("key_area.flow_rate");
        if (flow) {
          EXPECT_EQ(m.verdict, Verdict::info) << m.row << " " << m.name;
        } else if (m.verdict != Verdict::info) {
          ++other_judged;
        }
      }
      EXPECT_GT(other_judged, 0);
      EXPECT_EQ(overall_verdict(c), Overall::pass);
    } else {
      EXPECT_EQ(overall_verdict(c), Overall::fail);
    }
  }
}

TEST(CompareReport, TableMarkdownAndVerdictFiles) {
  TempDir t;
  Comparison c;
  compare_runs({hand_made(), "."}, {hand_made(560), "."}, "", c);
  c.label_a = "A", c.label_b = "B";
  const ToleranceSet set = parse_tolerances("[[rule]]\nmatch = \"*\"\nmax_z = 3\nmax_rel = 1e-9\n", "t.toml");
  apply_tolerances(c.metrics, set);
  EXPECT_FALSE(overall_pass(c));  // 60 m_S/s at 10 each: z = 4.2
  const std::string table = terminal_table(c);
  EXPECT_NE(table.find("outlet_flow.flow_rate [m_S/s]"), std::string::npos);
  EXPECT_NE(table.find("FAIL (|z| 4.24 > 3 and relative 0.107 > 1e-09)"), std::string::npos) << table;
  EXPECT_NE(table.find("FAIL: 3 pass, 1 fail, 1 info"), std::string::npos) << table;  // the series: info
  std::string plan_seen;
  write_report(c, set, (t.path / "rep").string(), [&](const std::string& plan) {
    plan_seen = plan;
    return 0;
  });
  EXPECT_EQ(plan_seen, (t.path / "rep" / "compare_plots.json").string());
  std::ifstream vin(t.path / "rep" / "verdict.json");
  const auto v = nlohmann::json::parse(vin);
  EXPECT_EQ(v["overall_pass"], false);
  EXPECT_EQ(v["counts"]["fail"], 1);
  bool flow_failed = false;
  for (const auto& m : v["metrics"]) flow_failed = flow_failed || (m["name"] == "outlet_flow.flow_rate" && m["verdict"] == "FAIL");
  EXPECT_TRUE(flow_failed);
  std::ifstream pin(plan_seen);
  const auto plan = nlohmann::json::parse(pin);
  EXPECT_EQ(plan["profiles"][0]["png"], "profile_key_area_normal_velocity.png");
  std::ifstream md(t.path / "rep" / "REPORT.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("![key_area.normal_velocity](profile_key_area_normal_velocity.png)"), std::string::npos);
  EXPECT_NE(text.find("**FAIL** (\\|z\\| 4.24 > 3"), std::string::npos);  // | escaped in a table cell
}

TEST(CompareCommand, ExitCodes) {
  TempDir t;
  write_run(t.path / "a", hand_made());
  Results moved = hand_made();
  moved.measurements["outlet_flow"].estimates["flow_rate"].mean += 10 * 10;  // 10 sigma
  write_run(t.path / "moved", moved);
  Results unrelated;
  unrelated.engine = "dem", unrelated.version = "x", unrelated.scene = {"u", "hopper", "s", "f", ""};
  write_run(t.path / "unrelated", unrelated);
  const std::string a = (t.path / "a").string();
  const PlotRunner none;
  EXPECT_EQ(run_compare({a, a, "", ""}, none), 0);
  EXPECT_EQ(run_compare({a, (t.path / "moved").string(), "", ""}, none), 1);
  EXPECT_NE(input_error([&] { run_compare({a, (t.path / "nope").string(), "", ""}, none); }).find("nope: no such"),
            std::string::npos);
  EXPECT_NE(input_error([&] { run_compare({a, (t.path / "unrelated").string(), "", ""}, none); })
                .find("nothing in common"),
            std::string::npos);
  std::ofstream(t.path / "bad.toml") << "[[rule]]\nmatch = \"*\"\nmax_sigma = 3\n";
  EXPECT_NE(input_error([&] { run_compare({a, a, (t.path / "bad.toml").string(), ""}, none); })
                .find("bad.toml: rule[1].max_sigma: unknown key"),
            std::string::npos);
  std::ofstream(t.path / "schema.json") << R"({"schema": "hopper-results", "schema_version": 7})";
  EXPECT_NE(input_error([&] { run_compare({a, (t.path / "schema.json").string(), "", ""}, none); })
                .find("schema_version 7"),
            std::string::npos);
}

// --- issue 23: verdicts ----------------------------------------------------------------

// A set that applies to nothing the runs share judged nothing: not a PASS (exit 3).
TEST(CompareVerdicts, NothingJudgedIsItsOwnVerdict) {
  TempDir t;
  write_run(t.path / "a", hand_made());
  std::ofstream(t.path / "series_only.toml") << "[[rule]]\nmatch = \"kinetic_energy.*\"\nkind = \"series\"\nmax_rel = 1e-9\n";
  const std::string a = (t.path / "a").string();
  EXPECT_EQ(run_compare({a, a, (t.path / "series_only.toml").string(), ""}, PlotRunner()), 3);
  Comparison c;
  compare_runs({hand_made(), "."}, {hand_made(), "."}, "", c);
  apply_tolerances(c.metrics, parse_tolerances(
                                  "[[rule]]\nmatch = \"kinetic_energy.*\"\nkind = \"series\"\nmax_rel = 1e-9\n", "t"));
  EXPECT_EQ(overall_verdict(c), Overall::nothing_judged);
  EXPECT_FALSE(overall_pass(c));
  EXPECT_NE(terminal_table(c).find("NOTHING JUDGED: 0 pass, 0 fail, 5 info"), std::string::npos) << terminal_table(c);
  EXPECT_EQ(verdict_record(c, {}).verdict, "NOTHING JUDGED");
}

// A golden (tolerances.toml beside results.json) brings its own set: a --set (another scene
// hash) no longer falls to timestep.toml, which has no rule for the golden's metrics.
TEST(CompareVerdicts, GoldenToleranceSetIsTheDefault) {
  TempDir t;
  write_run(t.path / "gold", hand_made());
  std::ofstream(t.path / "gold" / "tolerances.toml") << "[[rule]]\nmatch = \"outlet_flow.flow_rate\"\nmax_rel = 0\n";
  Results other = hand_made(500.5);  // 0.1 %, 0.05 sigma: timestep.toml passes it
  other.scene.sha256 = "sha-2";
  write_run(t.path / "run", other);
  const PlotRunner none;
  EXPECT_EQ(run_compare({(t.path / "gold").string(), (t.path / "run").string(), "", ""}, none), 1);
  EXPECT_EQ(run_compare({(t.path / "run").string(), (t.path / "gold" / "results.json").string(), "", ""}, none), 1);
  // Without the golden's set the same pair passes: what the trap was.
  fs::remove(t.path / "gold" / "tolerances.toml");
  EXPECT_EQ(run_compare({(t.path / "gold").string(), (t.path / "run").string(), "", ""}, none), 0);
}

TEST(CompareVerdicts, ProvenanceDifferencesNameEveryKey) {
  Results a = hand_made(), b = hand_made();
  a.scene.resolved_toml = "[material]\nfriction = 0.5\nyoungs_modulus_pa = 1e9\n[hopper]\noutlet_mm = 12\n";
  b.scene.resolved_toml = "[material]\nfriction = 0.495\nyoungs_modulus_pa = 1e9\n[hopper]\noutlet_mm = 16\nx = \"y\"\n";
  b.engine = "box2d", b.seed = 2, b.threads = 4, b.threads_used = 2, b.build = "clang";
  const auto d = provenance_differences(a, b);
  const std::vector<std::string> want = {"hopper.outlet_mm: 12 vs 16", "hopper.x: (absent) vs \"y\"",
                                         "material.friction: 0.5 vs 0.495", "engine: dem vs box2d", "seed: 1 vs 2",
                                         "threads: 1 vs 4 (2 used)", "build:  vs clang"};
  EXPECT_EQ(d, want);
  EXPECT_TRUE(provenance_differences(a, a).empty());
  Comparison c;
  compare_runs({a, "."}, {b, "."}, "", c);
  EXPECT_EQ(c.differences, want);
  // A seed that is a scene key (results.json's resolved scene has [scene] seed) is listed once.
  a.scene.resolved_toml = "[scene]\nseed = 1\n" + a.scene.resolved_toml;
  b.scene.resolved_toml = "[scene]\nseed = 2\n" + b.scene.resolved_toml;
  const auto s = provenance_differences(a, b);
  EXPECT_EQ(std::count_if(s.begin(), s.end(), [](const std::string& l) { return l.find("seed: ") != std::string::npos; }), 1);
  EXPECT_NE(std::find(s.begin(), s.end(), "scene.seed: 1 vs 2"), s.end());
}

// Settings and numbers derived from tested statistics are never judged by a `*` rule;
// the tests themselves (KS, Welch, Poisson) are.
TEST(CompareVerdicts, SettingsAndDerivedNumbersAreNotJudged) {
  Results a = hand_made(), b = hand_made();
  auto& ca = a.measurements["clogging"].values;
  auto& cb = b.measurements["clogging"].values;
  ca["unclog_retries"] = 2, cb["unclog_retries"] = 0;          // bookkeeping
  ca["tail_start"] = 10, cb["tail_start"] = 8;                  // where a fit started
  ca["mean_size_ci_lower"] = 0.94, cb["mean_size_ci_lower"] = 5.6;  // a CI's bound (KS p = 0.8)
  Comparison c;
  compare_runs({a, "."}, {b, "."}, "", c);
  EXPECT_TRUE(find(c, "clogging.unclog_retries").setting);
  EXPECT_TRUE(find(c, "clogging.tail_start").setting);
  EXPECT_EQ(find(c, "clogging.mean_size_ci_lower").kind, MetricKind::derived);
  // The shipped statistical sets: nothing of the three fails; identical.toml still sees the CI.
  for (const char* set : {"dem_vs_box2d", "timestep"}) {
    Comparison k = c;
    apply_tolerances(k.metrics, read_tolerances(tolerance_file(set)));
    for (const auto& m : k.metrics)
      if (m.name.starts_with("clogging.")) {
        EXPECT_EQ(m.verdict, Verdict::info) << set << " " << m.name << ": " << m.reason;
      }
  }
  Comparison k = c;
  apply_tolerances(k.metrics, read_tolerances(tolerance_file("identical")));
  EXPECT_EQ(find(k, "clogging.mean_size_ci_lower").verdict, Verdict::fail);
  EXPECT_EQ(find(k, "clogging.unclog_retries").verdict, Verdict::info);  // a setting: never
  const std::string table = terminal_table(k);
  EXPECT_EQ(table.find("\nclogging.unclog_retries"), std::string::npos) << table;  // not a table row
  EXPECT_NE(table.find("settings (inputs, bookkeeping; not judged): clogging.tail_start 10 vs 8; "
                       "clogging.unclog_retries 2 vs 0"),
            std::string::npos)
      << table;
}

// The terminal table fits 120 columns and names each metric once (a profile apart from the
// estimate of the same name).
TEST(CompareVerdicts, TerminalTableFits120ColumnsOneNamePerMetric) {
  Results a = hand_made(), b = hand_made(530);
  for (Results* r : {&a, &b}) {
    r->measurements["key_area"].estimates["normal_velocity"] = estimate(0.2, 0.01);
    r->measurements["a_measurement_with_a_very_long_name"].values["and_an_even_longer_key_for_its_value"] = 1;
  }
  Comparison c;
  compare_runs({a, "."}, {b, "."}, "", c);
  apply_tolerances(c.metrics, read_tolerances(tolerance_file("dem_vs_box2d")));
  const std::string table = terminal_table(c);
  std::istringstream in(table);
  std::set<std::string> names;
  for (std::string line; std::getline(in, line);) {
    EXPECT_LE(line.size(), kTerminalWidth) << line;
    const std::string first = line.substr(0, line.find("  "));
    EXPECT_TRUE(names.insert(first).second) << "named twice: " << first;
  }
  EXPECT_NE(table.find("key_area.normal_velocity (profile) [m/s]"), std::string::npos) << table;
}

}  // namespace
}  // namespace hopper
