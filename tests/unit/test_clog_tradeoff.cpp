// `hopper clog-tradeoff` (study/clog_tradeoff.hpp): the ladder of softened settings and the
// summary's verdicts on synthetic avalanche lists.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/input_error.hpp"
#include "core/material.hpp"
#include "core/scene_reader.hpp"
#include "measure/avalanche_stats.hpp"
#include "study/clog_tradeoff.hpp"

namespace hopper {
namespace {

const std::string kScene = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";

std::vector<std::string> with(std::vector<std::string> base, const std::vector<std::string>& more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

TEST(ClogTradeLadder, SoftensEAndTheWallsAndKeepsTheScenesFractionOfTheStabilityLimit) {
  const std::vector<std::string> base = {"material.wall_youngs_modulus_pa=2e9"};
  const Scene s = read_scene(kScene, base);
  const double e0 = s.material.youngs_modulus_pa, dt0 = s.time.dt_s, limit0 = stability(s).dt_limit_s;
  const auto l = clog_trade_ladder(kScene, base, {"1e9", "3e8", "1e8"}, true);
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[1].name, "dem_E3e8");
  EXPECT_EQ(l[3].name, "box2d");
  EXPECT_EQ(l[3].engine, "box2d");
  EXPECT_TRUE(l[3].overrides.empty());
  for (std::size_t k = 0; k < 3; ++k) {
    const double e = std::stod(l[k].token);
    // The stability limit at E, from the softened scene with the scene's dt (hand-made here).
    Scene probe = s;
    probe.material.youngs_modulus_pa = e, probe.material.wall_youngs_modulus_pa = 2e9 * e / e0;
    const double want = dt0 / limit0 * stability(probe).dt_limit_s;
    EXPECT_DOUBLE_EQ(l[k].dt_s, want) << l[k].name;
    if (k > 0) {
      EXPECT_GT(l[k].dt_s, l[k - 1].dt_s) << "softer grains take a longer step";
    }
    EXPECT_EQ(l[k].overrides, (std::vector<std::string>{fmt::format("material.youngs_modulus_pa={:.6g}", e),
                                                         fmt::format("material.wall_youngs_modulus_pa={:.6g}", 2e9 * e / e0),
                                                         fmt::format("time.dt_s={:.6g}", want)}));
    // The scene the overrides make is stable, at the reference's fraction of its limit (to
    // the 6 digits the overrides print).
    const Scene soft = read_scene(kScene, with(base, l[k].overrides));
    const StabilityReport st = stability(soft);
    EXPECT_TRUE(st.ok) << l[k].name << ": " << st.limiting;
    EXPECT_NEAR(soft.time.dt_s / st.dt_limit_s, dt0 / limit0, 1e-5) << l[k].name;
    EXPECT_NEAR(soft.material.wall_youngs_modulus_pa, 2e9 * e / e0, 5e-6 * 2e9 * e / e0);
    EXPECT_EQ(soft.material.youngs_modulus_pa, e);
  }
  // The reference at the scene's own E changes nothing but prints it.
  EXPECT_EQ(l[0].dt_s, dt0);
}

TEST(ClogTradeLadder, DefaultsToTheScenesEAndThreeSofterOnes) {
  const auto l = clog_trade_ladder(kScene, {}, {}, false);
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[0].youngs_pa, read_scene(kScene).material.youngs_modulus_pa);
  EXPECT_NEAR(l[3].youngs_pa, l[0].youngs_pa / 33.3, 1e-5 * l[3].youngs_pa);
}

TEST(ClogTradeLadder, RefusesBadTokensNamingTheFlag) {
  for (const auto& bad : std::vector<std::vector<std::string>>{
           {"abc"}, {"-1e9"}, {"0"}, {"1e9/.."}, {"inf"}, {"0x1p30"}, {"1e20"}, {"1"}, {"1e9", "1000000000"}}) {
    try {
      clog_trade_ladder(kScene, {}, bad, false);
      ADD_FAILURE() << bad.back() << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--youngs"), std::string::npos) << e.what();
    }
  }
}

// A setting's point from avalanche sizes, with clog-study's statistics.
ClogTradePoint point(const std::string& name, const std::vector<std::int64_t>& sizes, double steps_per_avalanche,
                     double ratio = 3) {
  ClogTradeSetting s;
  s.name = name, s.youngs_pa = 1e9;
  ClogStudyRow w;
  w.d_over_dm = ratio, w.avalanches = double(sizes.size()), w.avalanche_sizes = sizes;
  const AvalancheSummary a = summarize_avalanches(sizes);
  w.mean_size = a.mean_size, w.mean_size_stderr = a.size_sd / std::sqrt(w.avalanches);
  w.mean_size_ci_lower = a.mean_ci.lower, w.mean_size_ci_upper = a.mean_ci.upper;
  w.rel_error = a.mean_ci_half_width / a.mean_size;
  w.wall_s = w.avalanches, w.sim_s = 1;
  return clog_trade_point(s, w, 1000, std::uint64_t(steps_per_avalanche * w.avalanches / 1000));
}

// Sizes >= 1 of a geometric law of mean `mean`.
std::vector<std::int64_t> geometric(double mean, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::geometric_distribution<std::int64_t> g(1 / mean);
  std::vector<std::int64_t> s(n);
  for (auto& v : s) v = 1 + g(rng);
  return s;
}

TEST(ClogTradeSummary, SameLawIsWithinErrorTwiceTheMeanDiffers) {
  std::vector<ClogTradePoint> p = {point("dem_E1e9", geometric(30, 150, 1), 1e9),
                                   point("dem_E1e8", geometric(30, 150, 2), 3e8),
                                   point("dem_E3e7", geometric(60, 150, 3), 1e8)};
  compare_clog_points(p);
  EXPECT_EQ(p[0].verdict, "reference");
  EXPECT_EQ(p[1].verdict, "within error") << p[1].welch_p << " " << p[1].ks_p;
  EXPECT_GE(p[1].welch_p, 0.05);
  EXPECT_NEAR(p[1].ratio, 1, 3 * p[1].ratio_err);
  EXPECT_EQ(p[2].verdict, "differs");
  EXPECT_LT(p[2].welch_p, 0.05);
  EXPECT_GT(p[2].welch_z, 2);
  EXPECT_NEAR(p[2].ratio, 2, 3 * p[2].ratio_err);
  // The cheapest within error is the one of the same law, not the cheaper one that differs.
  EXPECT_EQ(cheapest_within_error(p),
            "cheapest DEM setting within error at every ratio: dem_E1e8 (E = 1e+09 Pa, dt = 0 s): 0.3 x the "
            "particle-steps per avalanche of the reference dem_E1e9, 1 x its wall s per avalanche");
  // Within error at one ratio but not at another: not named.
  p.push_back(point("dem_E1e9", geometric(30, 150, 4), 1e9, 4));
  p.push_back(point("dem_E1e8", geometric(90, 150, 5), 3e8, 4));
  compare_clog_points(p);
  EXPECT_EQ(p[4].verdict, "differs");
  EXPECT_EQ(cheapest_within_error(p), "cheapest DEM setting within error at every ratio: none (reference dem_E1e9)");
}

TEST(ClogTradeSummary, FewerThanTenAvalanchesIsTooFewAndAFailureIsShown) {
  std::vector<ClogTradePoint> p = {point("dem_E1e9", geometric(30, 150, 1), 1e9),
                                   point("dem_E1e8", geometric(30, 9, 2), 3e8)};
  ClogTradePoint failed;
  failed.setting = "dem_E1e7", failed.error = "run failed: error: unstable";
  p.push_back(failed);
  compare_clog_points(p);
  EXPECT_EQ(p[1].verdict, "too few avalanches");
  EXPECT_EQ(p[2].verdict, "failed");
  const std::string md = clog_tradeoff_markdown(p);
  EXPECT_NE(md.find("failed: run failed: error: unstable"), std::string::npos) << md;
  EXPECT_NE(md.find("| too few avalanches |"), std::string::npos) << md;
  EXPECT_NE(md.find("within error at every ratio: none"), std::string::npos) << md;
}

}  // namespace
}  // namespace hopper
