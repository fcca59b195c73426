// A documented reduction (issue 23): data/scenes/paper_reduced.toml is the campaign's
// reduced setting of paper.toml, its [reduction] names what it changes and the bias
// measured for it, and every run's results carry it; the campaign's sweep file uses it
// with the very scenes its committed runs were made from (same scene hash).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/scene_diff.hpp"
#include "core/scene_reader.hpp"
#include "io/results_json.hpp"
#include "io/sha256.hpp"
#include "run/reduction_note.hpp"
#include "run/run.hpp"
#include "study/sweep_file.hpp"
#include "tests/temp_dir.hpp"

using namespace hopper;

namespace {
const std::string kSrc = HOPPER_SOURCE_DIR;

using test::TempDir;

std::string read_error(const std::string& path, const std::vector<std::string>& ov = {}) {
  try {
    read_scene(path, ov);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ReducedScene, NamesWhatItReducesAndTheMeasuredBias) {
  const Scene s = read_scene(kSrc + "/data/scenes/paper_reduced.toml");
  ASSERT_TRUE(s.reduction);
  EXPECT_EQ(s.reduction->of, kSrc + "/data/scenes/paper.toml");
  EXPECT_DOUBLE_EQ(s.reduction->bias_lo_pct, -13.8);
  EXPECT_DOUBLE_EQ(s.reduction->bias_hi_pct, -9.4);
  EXPECT_EQ(s.reduction->source, "data/validation/REPORT.md");
  const auto& c = s.reduction->changes;
  EXPECT_NE(std::find(c.begin(), c.end(), "fill.fill_height_mm: 425 -> 175"), c.end());
  EXPECT_NE(std::find(c.begin(), c.end(), "time.dt_s: 1e-06 -> 2.7e-06"), c.end());
  EXPECT_EQ(c.size(), 9u);  // the campaign's nine keys, nothing else
  EXPECT_TRUE(s.reduction->overridden.empty());
  // The full scene is not a reduction.
  EXPECT_FALSE(read_scene(kSrc + "/data/scenes/paper.toml").reduction);
}

TEST(ReducedScene, OverridesOnTopStillSayItAndNameWhatTheyChangeAgain) {
  const Scene s = read_scene(kSrc + "/data/scenes/paper_reduced.toml",
                             {"hopper.outlet_mm=20", "fill.fill_height_mm=180"});
  ASSERT_TRUE(s.reduction);
  EXPECT_EQ(s.reduction->overridden, std::vector<std::string>{"fill.fill_height_mm"});
  const std::string line = reduction_line(reduction_info(*s.reduction));
  EXPECT_NE(line.find("reduced setting of " + kSrc + "/data/scenes/paper.toml"), std::string::npos) << line;
  EXPECT_NE(line.find("measured bias of outlet_flow.flow_rate -13.8 to -9.4 %"), std::string::npos) << line;
  EXPECT_NE(line.find("--set changed fill.fill_height_mm again"), std::string::npos) << line;
}

// The campaign's rows, resolved from the reduced scene, are key for key the scenes of its
// committed runs (made by an older build, whose canonical text differed in form, not in
// value), and hash like paper.toml with the campaign's former [set] of ten keys: the
// committed results stay the campaign's.
TEST(ReducedScene, TheCampaignResolvesToItsCommittedRuns) {
  const SweepFile f = read_sweep_file(kSrc + "/data/validation/campaign.toml");
  EXPECT_EQ(f.scene_path, kSrc + "/data/scenes/paper_reduced.toml");
  EXPECT_TRUE(f.base.empty());
  const std::vector<std::string> former_set = {
      "hopper.height_mm=225",     "fill.fill_height_mm=175",  "time.dt_s=2.7e-6",
      "run.transient_s=0.5",      "run.max_transient_s=1.5",  "run.target_rel_error=0.02",
      "run.min_duration_s=1.0",   "run.duration_s=6.0",       "output.snapshot_interval_s=0"};
  ASSERT_EQ(f.rows.size(), 32u);
  for (const auto& row : f.rows) {
    const Scene s = read_scene(f.scene_path, row.overrides);
    const Results committed = read_results(kSrc + "/data/validation/runs/" + row.name);
    EXPECT_EQ(changes_text(scene_differences(committed.scene.resolved_toml, canonical_toml(s))), "") << row.name;
    auto ov = former_set;
    ov.insert(ov.end(), row.overrides.begin(), row.overrides.end());
    const Scene former = read_scene(kSrc + "/data/scenes/paper.toml", ov);
    EXPECT_EQ(sha256_hex(canonical_toml(s)), sha256_hex(canonical_toml(former))) << row.name;
    EXPECT_EQ(fill_hash(s, "dem"), fill_hash(former, "dem")) << row.name;
  }
}

TEST(ReducedScene, ResultsCarryTheReductionAndTheEndLinePutsItBesideTheErrorBar) {
  const Scene s = read_scene(kSrc + "/data/scenes/paper_reduced.toml");
  Results r = results_header(s, "dem", 1);
  ASSERT_TRUE(r.reduction);
  auto& q = r.measurements["outlet_flow"].estimates["flow_rate"];
  q.mean = 1034.4, q.stderr_ = 17.0, q.unit = "m_S/s", q.blocks = 10;
  const Results back = results_from_json(to_json(r), "x");
  ASSERT_TRUE(back.reduction);
  EXPECT_EQ(back.reduction->changes, r.reduction->changes);
  EXPECT_EQ(back.reduction->quantity, "outlet_flow.flow_rate");
  EXPECT_DOUBLE_EQ(back.reduction->bias_lo_pct, -13.8);
  // The full setting's Q would be 1034.4 / (1 - 0.138) = 1200.0: 165.6 m_S/s, 9.7 error bars, away
  // (and 1034.4 / (1 - 0.094) = 1141.7: 107.3, 6.3 error bars, at the other end).
  const std::string end = reduction_beside_error(back);
  EXPECT_NE(end.find("107 to 166 m_S/s, 6.3 to 9.7x this run's error bar (+- 17)"), std::string::npos) << end;
  // An ordinary scene's results have none, and say nothing.
  const Results plain = results_header(read_scene(kSrc + "/data/scenes/paper.toml"), "dem", 1);
  EXPECT_FALSE(plain.reduction);
  EXPECT_FALSE(to_json(plain).contains("reduction"));
  EXPECT_EQ(reduction_beside_error(plain), "");
}

TEST(ReducedScene, BadReductionsNameFileKeyAndLimit) {
  TempDir t;
  t.write("full.toml", "[hopper]\nwidth_mm = 80\n");
  const auto ok = [&](const std::string& extra) {
    return "[reduction]\nof = \"full.toml\"\nsource = \"R.md\"\n" + extra + "[fill]\nfill_height_mm = 100\n";
  };
  EXPECT_EQ(read_error(t.write("a.toml", "extends = \"full.toml\"\n" + ok("bias_pct = [-5, -3]\n"))), "");
  const auto nobias = t.write("b.toml", ok(""));
  EXPECT_NE(read_error(nobias).find(nobias + ": reduction.bias_pct: missing"), std::string::npos);
  const auto far = t.write("c.toml", ok("bias_pct = -150\n"));
  EXPECT_NE(read_error(far).find("reduction.bias_pct: -150 is out of range"), std::string::npos) << read_error(far);
  const auto unknown = t.write("d.toml", ok("bias_pct = 1\nsigma = 3\n"));
  EXPECT_NE(read_error(unknown).find("reduction.sigma: unknown key"), std::string::npos) << read_error(unknown);
  const auto quantity = t.write("e.toml", ok("bias_pct = 1\nquantity = \"speed\"\n"));
  EXPECT_NE(read_error(quantity).find("reduction.quantity: 'speed' is not one of"), std::string::npos);
  const auto missing = t.write("f.toml", "[reduction]\nof = \"none.toml\"\nsource = \"R\"\nbias_pct = 1\n");
  EXPECT_NE(read_error(missing).find(missing + ": reduction.of = \"" + (t.path / "none.toml").string() +
                                     "\": " + (t.path / "none.toml").string() + ": no such file"),
            std::string::npos)
      << read_error(missing);
  // Nothing reduced, a reduction of itself, a reduction of a reduction: refused.
  t.write("same.toml", "[hopper]\nwidth_mm = 80\n[fill]\nfill_height_mm = 100\n");
  const auto same = t.write("g.toml", "extends = \"same.toml\"\n[reduction]\nof = \"same.toml\"\nsource = \"R\"\n"
                                      "bias_pct = 1\n");
  EXPECT_NE(read_error(same).find("reduces nothing"), std::string::npos) << read_error(same);
  const auto self = t.write("h.toml", "[reduction]\nof = \"h.toml\"\nsource = \"R\"\nbias_pct = 1\n");
  EXPECT_NE(read_error(self).find("cannot be a reduction of itself"), std::string::npos) << read_error(self);
  const auto twice = t.write("i.toml", "[reduction]\nof = \"a.toml\"\nsource = \"R\"\nbias_pct = 1\n");
  EXPECT_NE(read_error(twice).find("may not itself be a reduction"), std::string::npos) << read_error(twice);
}

TEST(SceneDiff, ScenesDifferKeyByKeyWithDefaultsForOmittedKeys) {
  const Scene a = read_scene(kSrc + "/data/scenes/paper.toml");
  const Scene b = read_scene(kSrc + "/data/scenes/paper.toml", {"hopper.outlet_mm=20", "scene.seed=3"});
  EXPECT_EQ(changes_text(scene_differences(a, b)), "hopper.outlet_mm: 30 -> 20, scene.seed: 1 -> 3");
  EXPECT_TRUE(scene_differences(a, a).empty());
}
