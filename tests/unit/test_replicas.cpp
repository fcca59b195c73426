// Replicas (issue 20): N piles of one sweep point pooled into one estimate. The pooled
// error is the between-replica standard error s/sqrt(N) when the piles scatter more than
// their block errors (checked against a hand computation), with a chi^2 test that fails
// for such piles and passes for piles consistent with their block errors; the same
// numbers reach every row of the point in table.json / .csv / .md and the Beverloo fit;
// replica seeds follow the documented rule; bad `replicas` values are refused by name.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/input_error.hpp"
#include "io/beverloo_io.hpp"
#include "io/sweep_table_io.hpp"
#include "measure/replica_stats.hpp"
#include "study/adaptive_sweep.hpp"
#include "study/replica_seeds.hpp"
#include "study/sweep_file.hpp"
#include "study/sweep_table.hpp"

using namespace hopper;
namespace fs = std::filesystem;

namespace {

// Five piles around 10 with block errors 1 that scatter by s = sqrt(10) = 3.16: 3x their errors.
const std::vector<double> kScattered = {10, 14, 6, 12, 8}, kConsistent = {10, 11, 9, 10.5, 9.5};
const std::vector<double> kOnes(5, 1.0);

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(Replicas, ScatterBeyondTheBlockErrorsGivesTheBetweenReplicaErrorAndFailsTheTest) {
  const ReplicaPool p = pool_replicas(kScattered, kOnes);
  // By hand: mean 10; deviations 0, 4, -4, 2, -2: sum of squares 40, s^2 = 40/4 = 10,
  // SE = sqrt(10/5) = sqrt(2); the floor 1/sqrt(5) = 0.447 is below it. chi2 = 40/1^2 = 40,
  // ndf 4, p = exp(-20) (1 + 20) = 4.33e-8 (the chi^2_4 survival function in closed form).
  EXPECT_EQ(p.replicas, 5);
  EXPECT_DOUBLE_EQ(p.mean, 10.0);
  EXPECT_NEAR(p.se_between, std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(p.block_err, 1.0);
  EXPECT_NEAR(p.err, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(p.error_used, kErrorBetween);
  EXPECT_NEAR(p.chi2, 40.0, 1e-12);
  EXPECT_EQ(p.ndf, 4);
  EXPECT_NEAR(p.p_value, 21 * std::exp(-20.0), 1e-12);
  EXPECT_LT(p.p_value, 0.01);
}

TEST(Replicas, PilesConsistentWithTheirBlockErrorsPassAndKeepTheBlockFloor) {
  const ReplicaPool p = pool_replicas(kConsistent, kOnes);
  // By hand: sum of squares 2.5, s^2 = 0.625, SE = sqrt(0.125) = 0.354 < 1/sqrt(5) = 0.447:
  // the floor wins. chi2 = 2.5, p = exp(-1.25) (1 + 1.25) = 0.645.
  EXPECT_NEAR(p.se_between, std::sqrt(0.125), 1e-12);
  EXPECT_NEAR(p.err, 1 / std::sqrt(5.0), 1e-12);
  EXPECT_EQ(p.error_used, kErrorBlockFloor);
  EXPECT_NEAR(p.chi2, 2.5, 1e-12);
  EXPECT_NEAR(p.p_value, 2.25 * std::exp(-1.25), 1e-12);
  EXPECT_GT(p.p_value, 0.01);
}

TEST(Replicas, ChiSquareIsAboutTheWeightedMean) {
  // x = 1, 3 with errors 1, 2: x_w = (1 + 3/4) / (1 + 1/4) = 1.4; chi2 = 0.16 + 2.56/4 = 0.8.
  const ReplicaPool p = pool_replicas(std::vector<double>{1, 3}, std::vector<double>{1, 2});
  EXPECT_DOUBLE_EQ(p.mean, 2.0);  // the mean itself is unweighted
  EXPECT_NEAR(p.chi2, 0.8, 1e-12);
  EXPECT_EQ(p.ndf, 1);
}

TEST(Replicas, OnePileKeepsItsBlockErrorFlaggedAndMissingValuesAreLeftOut) {
  const ReplicaPool one = pool_replicas(std::vector<double>{5}, std::vector<double>{0.3});
  EXPECT_EQ(one.replicas, 1);
  EXPECT_DOUBLE_EQ(one.err, 0.3);
  EXPECT_EQ(one.error_used, kErrorOnePile);
  EXPECT_TRUE(std::isnan(one.se_between));
  EXPECT_TRUE(std::isnan(one.chi2));
  EXPECT_EQ(one.ndf, 0);
  // A replica without a value is not counted; one without an error bar enters the mean
  // and s, not the chi^2.
  const ReplicaPool p = pool_replicas(std::vector<double>{NAN, 10, 14, 6}, std::vector<double>{1, 1, NAN, 1});
  EXPECT_EQ(p.replicas, 3);
  EXPECT_DOUBLE_EQ(p.mean, 10.0);
  EXPECT_EQ(p.ndf, 1);
  EXPECT_NEAR(p.chi2, 8.0, 1e-12);  // 10 and 6 about 8
  const ReplicaPool none = pool_replicas(std::vector<double>{NAN}, std::vector<double>{1});
  EXPECT_EQ(none.replicas, 0);
  EXPECT_EQ(none.error_used, kErrorNone);
}

TEST(Replicas, SeedsFollowTheDocumentedRule) {
  EXPECT_EQ(replica_seed(1, 0), 1u);  // replica 0: the point's seed (N = 1 sweeps unchanged)
  // splitmix64(seed + r * 0x9E3779B97F4A7C15) >> 11, computed independently (Python).
  EXPECT_EQ(replica_seed(1, 1), 5103132997656651u);
  EXPECT_EQ(replica_seed(1, 2), 6717404888216029u);
  EXPECT_EQ(replica_seed(42, 1), 6679422623415661u);
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 50; ++s)
    for (int r = 1; r < kMaxReplicas; ++r) {
      const auto v = replica_seed(s, r);
      EXPECT_LT(v, std::uint64_t(1) << 53);  // what scene.seed accepts
      seen.insert(v);
    }
  EXPECT_EQ(seen.size(), 50u * (kMaxReplicas - 1));  // no two alike
}

namespace {

struct SweepDir {
  fs::path dir;
  explicit SweepDir(const std::string& name) : dir(fs::temp_directory_path() / name) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~SweepDir() { fs::remove_all(dir); }
  std::string file(const std::string& body) const {
    const fs::path p = dir / "sweep.toml";
    std::ofstream(p) << fmt::format("scene = \"{}/tests/scenes/small_hopper.toml\"\n{}", HOPPER_SOURCE_DIR, body);
    return p.string();
  }
};

}  // namespace

TEST(Replicas, SweepFileMakesNRunsPerPointWithTheirSeeds) {
  const SweepDir d("hopper_test_replicas_file");
  const SweepFile f = read_sweep_file(d.file("replicas = 3\n[set]\n\"scene.seed\" = 7\n[axes]\n\"hopper.outlet_mm\" = [12, 14]\n"));
  ASSERT_EQ(f.rows.size(), 6u);
  EXPECT_EQ(f.rows[0].name, "outlet_mm-12_r0");
  EXPECT_EQ(f.rows[5].name, "outlet_mm-14_r2");
  for (std::size_t i = 0; i < 6; ++i) {
    const int r = int(i % 3);
    EXPECT_EQ(f.rows[i].point, i < 3 ? "outlet_mm-12" : "outlet_mm-14");
    EXPECT_EQ(f.rows[i].replica, r);
    EXPECT_EQ(f.rows[i].overrides.back(), fmt::format("scene.seed={}", replica_seed(7, r)));
  }
  // --replicas over the file's; 1 is the sweep of before (names, no seed override).
  const SweepFile one = read_sweep_file(f.path, {}, 1);
  ASSERT_EQ(one.rows.size(), 2u);
  EXPECT_EQ(one.rows[0].name, "outlet_mm-12");
  EXPECT_EQ(one.rows[0].point, "outlet_mm-12");
  EXPECT_EQ(one.rows[0].overrides.size(), 1u);
}

TEST(Replicas, BadReplicaCountsAreRefusedByFileKeyAndLimit) {
  const SweepDir d("hopper_test_replicas_bad");
  for (const char* v : {"0", "1.5", "65", "\"3\"", "-2"}) {
    const std::string path = d.file(fmt::format("replicas = {}\n[axes]\n\"hopper.outlet_mm\" = [12]\n", v));
    try {
      read_sweep_file(path);
      ADD_FAILURE() << "replicas = " << v << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": replicas: must be an integer in [1, 64]") << v;
    }
  }
  const std::string ok = d.file("[axes]\n\"hopper.outlet_mm\" = [12]\n");
  for (int v : {0, 65}) {
    try {
      read_sweep_file(ok, {}, v);
      ADD_FAILURE() << "--replicas " << v << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), "--replicas: must be an integer in [1, 64]");
    }
  }
}

namespace {
// A finished replica run of a synthetic sweep (no simulation): its outlet and key-area Q.
SweepRun replica_run(const std::string& point, int replica, double outlet_mm, double q, double q_err) {
  SweepRun r;
  r.row.name = fmt::format("{}_r{}", point, replica), r.row.point = point, r.row.replica = replica;
  r.row.overrides = {"hopper.outlet_mm=" + std::to_string(outlet_mm), "scene.seed=" + std::to_string(replica + 1)};
  r.ok = true;
  auto& e = r.results.measurements["outlet_flow"].estimates["flow_rate"];
  e.mean = q, e.stderr_ = q_err, e.unit = "m_S/s", e.blocks = 10, e.steady = true;
  auto& k = r.results.measurements["key_area"].estimates["flow_rate"];
  k.mean = q, k.stderr_ = q_err, k.unit = "m_S/s", k.blocks = 10, k.steady = true;
  return r;
}
}  // namespace

// The synthetic sweep table: four outlets of five piles each, the piles scattering 3x their
// block errors at D = 12 and consistently elsewhere; the pooled numbers reach every row of
// the point through the one writer and reader, the Markdown and CSV say which error, and
// the Beverloo fit has one point per outlet, weighted by the pooled errors.
TEST(Replicas, SyntheticSweepTableCarriesThePooledErrors) {
  const SweepDir d("hopper_test_replicas_table");
  SweepFile f;
  f.path = (d.dir / "sweep.toml").string();
  f.scene_path = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";
  f.base = {"grains.big_mass_fraction=0"};
  std::vector<SweepRun> runs;
  for (double D : {12.0, 14.0, 16.0, 18.0}) {
    const std::string point = fmt::format("D{}", int(D));
    const double q0 = 3e5 * std::sqrt(9.81) * std::pow(D * 1e-3 - 1.5 * 2e-3, 1.5);  // Beverloo, k 1.5, d 2 mm
    for (int r = 0; r < 5; ++r)
      runs.push_back(replica_run(point, r, D, q0 - 10 + (D == 12 ? kScattered[r] : kConsistent[r]), 1.0));
  }
  for (auto& r : runs) r.dir = (d.dir / r.row.name).string();
  const std::string md = merge_sweep(f, d.dir.string(), runs);
  const auto rows = read_sweep_table(d.dir.string());
  ASSERT_EQ(rows.size(), 20u);
  for (int r = 0; r < 5; ++r) {
    const SweepTableRow& w = rows[std::size_t(r)];
    EXPECT_EQ(w.point, "D12");
    EXPECT_EQ(w.replica, r);
    EXPECT_EQ(w.point_flow.replicas, 5);
    EXPECT_NEAR(w.point_flow.err, std::sqrt(2.0), 1e-9);  // the hand computation above
    EXPECT_EQ(w.point_flow.error_used, kErrorBetween);
    EXPECT_LT(w.point_flow.p_value, 0.01);
    EXPECT_EQ(w.point_key_area_flow.error_used, kErrorBetween);
  }
  EXPECT_EQ(rows[5].point_flow.error_used, kErrorBlockFloor);
  EXPECT_GT(rows[5].point_flow.p_value, 0.01);
  // Markdown: a table of points saying which error each used; CSV: the columns.
  EXPECT_NE(md.find(fmt::format("| D12 | dem | 12 | 0 | {:g} | 5 of 5 | {:.1f} +- 1.4 (between_replicas) |",
                                rows[0].size_ratio, rows[0].point_flow.mean)),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("(block_floor)"), std::string::npos) << md;
  const std::string csv = slurp(d.dir / "table.csv");
  EXPECT_NE(csv.find("point_flow_err,point_flow_error_used,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",D12,0,5,"), std::string::npos) << csv;
  // Beverloo: one point per outlet, not one per pile.
  const auto fits = read_beverloo((d.dir / "beverloo.json").string());
  ASSERT_EQ(fits.size(), 1u);
  const BeverlooFitRecord& b = fits[0];
  EXPECT_EQ(b.points, 4);
  // Which errors the points carried, k's profile interval around the fit, the refits.
  EXPECT_EQ(b.error_used, "between_replicas x 1, block_floor x 3");
  EXPECT_LT(b.k_lo, b.k_profile);
  EXPECT_GT(b.k_hi, b.k_profile);
  EXPECT_NEAR(b.k_profile, b.k, 3 * b.k_err);
  ASSERT_TRUE(b.drop_smallest.has_value());
  EXPECT_EQ(b.drop_smallest->dropped_outlet_mm, 12);
  EXPECT_EQ(b.drop_smallest->points, 3);
  EXPECT_TRUE(b.drop_smallest->failed.empty()) << b.drop_smallest->failed;
  ASSERT_TRUE(b.key_area.has_value());  // the same numbers as the outlet here: the same k
  EXPECT_DOUBLE_EQ(b.key_area->k, b.k);
  EXPECT_NE(md.find(beverloo_summary(b)), std::string::npos) << md;
  EXPECT_NE(md.find("without D = 12 mm: k = "), std::string::npos) << md;
}

// A table written before replicas: each row its own point of one pile, its block error flagged.
TEST(Replicas, OldTablesReadAsOnePilePerPoint) {
  const SweepDir d("hopper_test_replicas_old");
  std::ofstream(d.dir / "table.json")
      << R"([{"name": "a", "dir": "a", "ok": true, "steady": true, "flow_mS_per_s": 12.5, "flow_err": 0.5},
             {"name": "b", "dir": "b", "ok": true, "steady": false, "flow_mS_per_s": 11, "flow_err": 0.4}])";
  const auto rows = read_sweep_table(d.dir.string());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].point, "a");
  EXPECT_EQ(rows[0].replica, 0);
  EXPECT_EQ(rows[0].point_flow.replicas, 1);
  EXPECT_EQ(rows[0].point_flow.err, 0.5);
  EXPECT_EQ(rows[0].point_flow.error_used, kErrorOnePile);
  EXPECT_EQ(rows[0].point_key_area_flow.replicas, 0);  // no key-area Q in it
  EXPECT_EQ(rows[1].point_flow.replicas, 0);           // unsteady: not pooled, as the writer does
}

// --- adaptive replicas (issue 20 point 2) ---------------------------------------------------

namespace {
// A point grown as the sweep loop grows it: one more run while decide_replicas says "more".
// `runs` are the piles in seed order; returns the decision it stops with.
ReplicaDecision grow(const std::vector<ReplicaRunValue>& runs, double target, int max_runs, int start = 2) {
  for (std::size_t n = std::size_t(start);; ++n) {
    const ReplicaDecision d = decide_replicas(std::span(runs).first(std::min(n, runs.size())), target, max_runs);
    if (d.stop != std::string(kStopMore) || n >= runs.size()) return d;
  }
}
ReplicaRunValue pile(double q, double e = 0.5) { return {q, e, true, true}; }
ReplicaRunValue clogged() { return {NAN, NAN, false, true}; }
}  // namespace

// Synthetic piles around Q = 100, target 1.2 % (err <= 1.2): tight piles stop at 3 (not at 2,
// where they already meet the target: the >= 3 rule); piles scattering by s = 2.5 need 5
// (rel. error 2.0 %, 1.43 %, 1.11 % at N = 3, 4, 5); wide ones stop at the cap of 4.
TEST(AdaptiveReplicas, PointsStopAtThreeFiveAndTheCap) {
  const double target = 0.012;
  const std::vector<ReplicaRunValue> tight = {pile(100), pile(100.5), pile(99.5), pile(100), pile(100)};
  const ReplicaDecision two = decide_replicas(std::span(tight).first(2), target, 8);
  EXPECT_LT(two.rel_err, target);           // s/sqrt(2) = 0.25, floor 0.35: 0.35 %
  EXPECT_STREQ(two.stop, kStopMore);       // but 2 piles never stop on the target
  const ReplicaDecision t3 = grow(tight, target, 8);
  EXPECT_STREQ(t3.stop, kStopTarget);
  EXPECT_EQ(t3.runs, 3);
  EXPECT_EQ(t3.replicas, 3);
  EXPECT_NEAR(t3.rel_err, 0.5 / std::sqrt(3.0) / 100, 1e-12);

  const std::vector<ReplicaRunValue> scattered = {pile(100), pile(104), pile(97), pile(100), pile(100), pile(100)};
  for (int n : {3, 4}) EXPECT_STREQ(decide_replicas(std::span(scattered).first(std::size_t(n)), target, 8).stop, kStopMore) << n;
  const ReplicaDecision t5 = grow(scattered, target, 8);
  EXPECT_STREQ(t5.stop, kStopTarget);
  EXPECT_EQ(t5.runs, 5);
  EXPECT_NEAR(t5.rel_err, std::sqrt(24.8 / 4 / 5) / 100.2, 1e-12);

  const std::vector<ReplicaRunValue> wide = {pile(100), pile(110), pile(90), pile(105), pile(100)};
  const ReplicaDecision cap = grow(wide, target, 4);
  EXPECT_STREQ(cap.stop, kStopCap);
  EXPECT_EQ(cap.runs, 4);
  EXPECT_GT(cap.rel_err, target);
  // A cap of 2 (replicas = replicas_max = 2): the cap, never the target, however tight.
  EXPECT_STREQ(decide_replicas(std::span(tight).first(2), target, 2).stop, kStopCap);
}

// A clogged (or unsteady) run is not a replica of N but is a run of the cap: the tight piles
// with a clog second stop at 4 runs (3 replicas), and at a cap of 3 on the cap with 2. A run
// not done stops the point until the sweep is run again.
TEST(AdaptiveReplicas, ClogsCountTowardTheCapNotTowardN) {
  const std::vector<ReplicaRunValue> runs = {pile(100), clogged(), pile(100.5), pile(99.5), pile(100)};
  const ReplicaDecision d = grow(runs, 0.012, 8);
  EXPECT_STREQ(d.stop, kStopTarget);
  EXPECT_EQ(d.runs, 4);
  EXPECT_EQ(d.replicas, 3);
  const ReplicaDecision c = grow(runs, 0.012, 3);
  EXPECT_STREQ(c.stop, kStopCap);
  EXPECT_EQ(c.runs, 3);
  EXPECT_EQ(c.replicas, 2);
  std::vector<ReplicaRunValue> failed = {pile(100), pile(100.5), pile(99.5)};
  failed[1].done = failed[1].counts = false;
  EXPECT_STREQ(decide_replicas(failed, 0.012, 8).stop, kStopNotDone);
}

// The keys: replica r of a point is the same pile at any N (the fixed-N sweep's replica r),
// replica naming even from replicas = 1; bad values name the file, the key and the limit.
TEST(AdaptiveReplicas, SweepFileKeysAndTheirLimits) {
  const SweepDir d("hopper_test_adaptive_keys");
  const std::string axes = "[set]\n\"scene.seed\" = 7\n[axes]\n\"hopper.outlet_mm\" = [12, 14]\n";
  const SweepFile f = read_sweep_file(d.file("replicas = 2\nreplicas_target = 0.01\nreplicas_max = 5\n"
                                             "replicas_quantity = \"key_area_flow\"\n" + axes));
  EXPECT_TRUE(f.adaptive());
  EXPECT_EQ(f.replicas_max, 5);
  EXPECT_EQ(f.replicas_quantity, "key_area_flow");
  ASSERT_EQ(f.rows.size(), 4u);
  const auto grown = replica_rows(f, {2, 4});
  ASSERT_EQ(grown.size(), 6u);
  EXPECT_EQ(grown[5].name, "outlet_mm-14_r3");
  EXPECT_EQ(grown[5].overrides.back(), fmt::format("scene.seed={}", replica_seed(7, 3)));
  EXPECT_EQ(grown[0].overrides, f.rows[0].overrides);
  const SweepFile fixed = read_sweep_file(d.file("replicas = 4\n" + axes));
  EXPECT_FALSE(fixed.adaptive());
  EXPECT_EQ(grown[5].overrides, fixed.rows[7].overrides);  // the fixed-N sweep's replica 3
  const SweepFile one = read_sweep_file(d.file("replicas_target = 0.01\nreplicas_max = 3\n" + axes));
  EXPECT_EQ(one.rows[0].name, "outlet_mm-12_r0");
  // The flags over the file's.
  const SweepFile cli = read_sweep_file(d.file("replicas = 2\n" + axes), {}, -1, 0.05, 6);
  EXPECT_DOUBLE_EQ(cli.replicas_target, 0.05);
  EXPECT_EQ(cli.replicas_max, 6);
  for (const auto& [body, what] : std::vector<std::pair<std::string, std::string>>{
           {"replicas_target = 0\nreplicas_max = 4\n", "replicas_target: must be a number in (0, 1]"},
           {"replicas_target = -0.1\nreplicas_max = 4\n", "replicas_target: must be a number in (0, 1]"},
           {"replicas_target = \"0.01\"\nreplicas_max = 4\n", "replicas_target: must be a number in (0, 1]"},
           {"replicas = 3\nreplicas_target = 0.01\nreplicas_max = 2\n",
            "replicas_max: 2 is below replicas = 3: must be an integer in [3, 64]"},
           {"replicas_target = 0.01\nreplicas_max = 65\n", "replicas_max: must be an integer in [replicas, 64]"},
           {"replicas = 1\nreplicas_target = 0.01\nreplicas_max = 2\n",
            "replicas_max: 2 is below 3: a point stops on replicas_target only with at least 3 replicas"},
           {"replicas_target = 0.01\n", "replicas_max: missing: replicas_target needs a cap"},
           {"replicas_max = 4\n", "replicas_max: needs replicas_target"},
           {"replicas_target = 0.01\nreplicas_max = 4\nreplicas_quantity = \"packing\"\n",
            "replicas_quantity: must be \"outlet_flow\" or \"key_area_flow\""}}) {
    const std::string path = d.file(body + axes);
    try {
      read_sweep_file(path);
      ADD_FAILURE() << body << " accepted";
    } catch (const InputError& e) {
      EXPECT_TRUE(std::string(e.what()).starts_with(path + ": " + what)) << e.what();
    }
  }
}

// A key-area target on a scene that does not measure the key area could never be met: refused
// before anything runs, naming the file and the point; the outlet quantity needs no key area.
TEST(AdaptiveReplicas, KeyAreaTargetNeedsTheKeyArea) {
  const SweepDir d("hopper_test_adaptive_key_off");
  const std::string head = "replicas_target = 0.02\nreplicas_max = 4\n";
  const std::string axes = "[axes]\n\"hopper.outlet_mm\" = [12, 14]\n";
  const std::string off = "[set]\n\"measure.key_area\" = false\n";
  const std::string path = d.file(head + "replicas_quantity = \"key_area_flow\"\n" + off + axes);
  try {
    check_replicas_quantity(read_sweep_file(path));
    ADD_FAILURE() << "a key-area target without the key area was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with(path + ": replicas_quantity = \"key_area_flow\" needs measure.key_area"))
        << e.what();
    EXPECT_NE(std::string(e.what()).find("point outlet_mm-12"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(check_replicas_quantity(read_sweep_file(d.file(head + off + axes))));
  EXPECT_NO_THROW(check_replicas_quantity(read_sweep_file(d.file(head + "replicas_quantity = \"key_area_flow\"\n" + axes))));
}

// The table: an adaptive point's outcome goes through the one writer and reader (JSON), CSV
// columns last; a sweep of fixed N writes none of it (its table as before).
TEST(AdaptiveReplicas, TableCarriesTheOutcomeOnlyWhenAdaptive) {
  SweepTableRow w;
  w.name = "D14_r0", w.dir = w.name, w.results = w.name + "/results.json", w.point = "D14", w.ok = true;
  const std::string fixed_csv = sweep_table_csv({w});
  EXPECT_EQ(sweep_table_json({w}).find("adaptive"), std::string::npos);
  EXPECT_EQ(fixed_csv.find("adaptive"), std::string::npos);
  EXPECT_EQ(adaptive_summary({w}), "");
  w.adaptive_stop = kStopCap, w.adaptive_quantity = "key_area_flow", w.adaptive_target = 0.02;
  w.adaptive_max = 6, w.adaptive_runs = 6, w.adaptive_replicas = 5, w.adaptive_rel_err = 0.031;
  const SweepDir d("hopper_test_adaptive_table");
  std::ofstream(d.dir / "table.json") << sweep_table_json({w});
  const auto back = read_sweep_table((d.dir / "table.json").string());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].adaptive_stop, "cap");
  EXPECT_EQ(back[0].adaptive_quantity, "key_area_flow");
  EXPECT_DOUBLE_EQ(back[0].adaptive_target, 0.02);
  EXPECT_EQ(back[0].adaptive_runs, 6);
  EXPECT_EQ(back[0].adaptive_replicas, 5);
  EXPECT_DOUBLE_EQ(back[0].adaptive_rel_err, 0.031);
  const std::string csv = sweep_table_csv({w});
  EXPECT_EQ(csv.substr(0, fixed_csv.find('\n')), fixed_csv.substr(0, fixed_csv.find('\n')));  // the old columns first
  EXPECT_NE(csv.find(",dir,adaptive_quantity,adaptive_target,adaptive_max,adaptive_runs,adaptive_replicas,"
                     "adaptive_rel_err,adaptive_stop\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",key_area_flow,0.02,6,6,5,0.031,cap\n"), std::string::npos) << csv;
  EXPECT_EQ(adaptive_summary({w}), "adaptive replicas: 0 of 1 points met the target 0.02 (relative pooled error of "
                                   "key_area_flow); 1 stopped at the cap of 6 runs");
}
