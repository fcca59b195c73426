// The statistics of the Beverloo fit, the clogging studies and the comparison tool, on
// synthetic data whose answers are known: exact values for noise-free data, and over
// seeded noisy replicas that the error bars are right (pulls of mean 0 and width 1, interval
// coverage) and that p-values are uniform under the null.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "compare/stats.hpp"
#include "measure/avalanche_stats.hpp"
#include "measure/beverloo_fit.hpp"

namespace hopper {
namespace {

struct PullSummary {
  double mean = 0, sd = 0;
};

PullSummary summarize(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return {mean, std::sqrt(ss / (n - 1))};
}

// One-sample Kolmogorov-Smirnov p-value of x against U(0, 1) (asymptotic, n large).
double uniformity_p(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    d = std::max({d, (i + 1) / n - x[i], x[i] - i / n});
  return kolmogorov_survival(std::sqrt(n) * d);
}

double fraction_at_most(const std::vector<double>& p, double alpha) {
  return static_cast<double>(std::count_if(p.begin(), p.end(), [&](double v) { return v <= alpha; })) /
         static_cast<double>(p.size());
}

// ---------------------------------------------------------------- Beverloo

constexpr double c_true = 0.6, k_true = 1.5, d_true_m = 2e-3, g_true = 3.0315;
constexpr double rel_noise = 0.02;

double beverloo_q(double d_outlet_m) {
  return c_true * std::sqrt(g_true) * std::pow(d_outlet_m - k_true * d_true_m, 1.5);
}

std::vector<BeverlooPoint> beverloo_data(std::mt19937_64* rng) {
  std::vector<BeverlooPoint> pts;
  std::normal_distribution<double> gauss(0, 1);
  for (double d_mm = 9; d_mm <= 30.001; d_mm += 3) {
    const double q = beverloo_q(d_mm * 1e-3);
    const double sigma = rel_noise * q;
    pts.push_back({d_mm * 1e-3, rng ? q + sigma * gauss(*rng) : q, sigma, true, ""});
  }
  return pts;
}

TEST(BeverlooFit, MassMeanDiameterIsTheMassWeightedMean) {
  EXPECT_DOUBLE_EQ(mass_mean_diameter(0.0, 2e-3, 2.4e-3), 2e-3);
  EXPECT_DOUBLE_EQ(mass_mean_diameter(1.0, 2e-3, 2.4e-3), 2.4e-3);
  EXPECT_NEAR(mass_mean_diameter(0.5, 2e-3, 2.4e-3), 2.2e-3, 1e-15);
  EXPECT_THROW(mass_mean_diameter(1.5, 2e-3, 2.4e-3), std::invalid_argument);
}

TEST(BeverlooFit, NoiseFreeDataGiveTheExactLaw) {
  const auto pts = beverloo_data(nullptr);
  const BeverlooFit fit = fit_beverloo(pts, g_true, d_true_m);
  EXPECT_NEAR(fit.c, c_true, 1e-10 * c_true);
  EXPECT_NEAR(fit.k, k_true, 1e-10 * k_true);
  EXPECT_LT(fit.chi2, 1e-18);
  EXPECT_EQ(fit.ndf, static_cast<int>(pts.size()) - 2);
  EXPECT_EQ(fit.points_used, static_cast<int>(pts.size()));
  ASSERT_TRUE(fit.free_exponent.has_value());
  EXPECT_NEAR(fit.free_exponent->n, 1.5, 1e-8);
  EXPECT_NEAR(fit.free_exponent->k, k_true, 1e-7);
  EXPECT_NEAR(fit.free_exponent->a, c_true * std::sqrt(g_true), 1e-7 * c_true);
  // Errors follow from the stated 2 % errors even when the fit is perfect.
  EXPECT_GT(fit.c_err, 0);
  EXPECT_GT(fit.k_err, 0);
  EXPECT_LT(fit.c_err, 0.1 * c_true);
}

TEST(BeverlooFit, FreeExponentRecoversANonBeverlooExponent) {
  // Data from n = 1.8: the exponent-free fit must see it (the linear fit cannot).
  std::vector<BeverlooPoint> pts;
  for (double d_mm = 9; d_mm <= 30.001; d_mm += 3) {
    const double q = 0.2 * std::pow(d_mm * 1e-3 - 2.5e-3, 1.8);
    pts.push_back({d_mm * 1e-3, q, 0.01 * q, true, ""});
  }
  const BeverlooFreeExponentFit fit = fit_beverloo_free_exponent(pts, g_true, 2e-3);
  EXPECT_TRUE(fit.converged);
  EXPECT_NEAR(fit.n, 1.8, 1e-7);
  EXPECT_NEAR(fit.k, 1.25, 1e-6);
  EXPECT_NEAR(fit.a, 0.2, 1e-6);
  // The 3/2 law is then rejected by the linear fit's chi^2.
  EXPECT_LT(fit_beverloo(pts, g_true, 2e-3).p_value, 1e-6);
}

TEST(BeverlooFit, NoisyFitIsWithinThreeSigmaOfTruth) {
  std::mt19937_64 rng(12345);
  const auto pts = beverloo_data(&rng);
  const BeverlooFit fit = fit_beverloo(pts, g_true, d_true_m);
  EXPECT_LT(std::abs(fit.c - c_true), 3 * fit.c_err);
  EXPECT_LT(std::abs(fit.k - k_true), 3 * fit.k_err);
  EXPECT_GT(fit.p_value, 0.001);
  ASSERT_TRUE(fit.free_exponent.has_value());
  EXPECT_LT(std::abs(fit.free_exponent->n - 1.5), 3 * fit.free_exponent->n_err);
  // a and b are anticorrelated, which makes C and k positively correlated: a larger k
  // shifts the curve to larger D, and a larger C restores the flow.
  EXPECT_GT(fit.cov_c_k, 0);
  std::printf("[stats] noisy Beverloo: C = %.4f +- %.4f, k = %.3f +- %.3f, chi2/ndf = %.2f/%d, "
              "n = %.3f +- %.3f (%d iterations)\n",
              fit.c, fit.c_err, fit.k, fit.k_err, fit.chi2, fit.ndf, fit.free_exponent->n,
              fit.free_exponent->n_err, fit.free_exponent->iterations);
}

TEST(BeverlooFit, PullsOverReplicasHaveUnitWidth) {
  // This checks the error bars, not only the values: the (a, b) covariance must be
  // propagated into C and k, or k's pulls come out too wide or too narrow.
  std::mt19937_64 rng(2024);
  std::vector<double> pull_c, pull_k, pull_n, p_values;
  for (int rep = 0; rep < 200; ++rep) {
    const auto pts = beverloo_data(&rng);
    const BeverlooFit fit = fit_beverloo(pts, g_true, d_true_m);
    pull_c.push_back((fit.c - c_true) / fit.c_err);
    pull_k.push_back((fit.k - k_true) / fit.k_err);
    p_values.push_back(fit.p_value);
    ASSERT_TRUE(fit.free_exponent.has_value());
    pull_n.push_back((fit.free_exponent->n - 1.5) / fit.free_exponent->n_err);
  }
  for (const auto* pulls : {&pull_c, &pull_k, &pull_n}) {
    const PullSummary s = summarize(*pulls);
    EXPECT_NEAR(s.mean, 0, 0.25);
    EXPECT_NEAR(s.sd, 1, 0.15);
    std::printf("[stats] Beverloo pulls (C, k, n in turn): mean %.3f, sd %.3f\n", s.mean, s.sd);
  }
  EXPECT_GT(uniformity_p(p_values), 0.01);  // chi^2 p-values are uniform for right errors
}

TEST(BeverlooFit, ExcludedPointsAreKeptWithTheirReason) {
  auto pts = beverloo_data(nullptr);
  pts.push_back({6e-3, 0.0, 0.0, false, "clogged"});
  pts.push_back({7e-3, 1.0, 1.0, false, "unsteady"});
  const BeverlooFit fit = fit_beverloo(pts, g_true, d_true_m);
  ASSERT_EQ(fit.excluded.size(), 2u);
  EXPECT_EQ(fit.excluded[0].reason, "clogged");
  EXPECT_EQ(fit.excluded[1].reason, "unsteady");
  EXPECT_NEAR(fit.c, c_true, 1e-10);  // and they do not enter the fit
}

TEST(BeverlooFit, RefusesTooFewPointsAndNonPositiveValues) {
  auto pts = beverloo_data(nullptr);
  std::vector<BeverlooPoint> two(pts.begin(), pts.begin() + 2);
  EXPECT_THROW(fit_beverloo(two, g_true, d_true_m), std::invalid_argument);
  auto three = std::vector<BeverlooPoint>(pts.begin(), pts.begin() + 3);
  EXPECT_NO_THROW(fit_beverloo(three, g_true, d_true_m));
  EXPECT_THROW(fit_beverloo_free_exponent(three, g_true, d_true_m), std::invalid_argument);
  auto bad_q = pts;
  bad_q[2].q = 0;
  EXPECT_THROW(fit_beverloo(bad_q, g_true, d_true_m), std::invalid_argument);
  auto bad_err = pts;
  bad_err[3].q_err = -1;
  EXPECT_THROW(fit_beverloo(bad_err, g_true, d_true_m), std::invalid_argument);
  auto excluded = pts;
  for (std::size_t i = 2; i < excluded.size(); ++i) excluded[i].included = false;
  EXPECT_THROW(fit_beverloo(excluded, g_true, d_true_m), std::invalid_argument);
}

TEST(BeverlooFit, DimensionlessCFromTheAreaFlowOfOneUnit) {
  // Q in m_S/s: one unit is A_S / phi of bulk area per second.
  const double d_s = 2e-3, phi = 0.8, a_s = M_PI * d_s * d_s / 4;
  EXPECT_DOUBLE_EQ(beverloo_c_dimensionless(1e3, a_s / phi), 1e3 * a_s / phi);
}

// ---------------------------------------------------------------- avalanches

std::vector<std::int64_t> geometric_sizes(std::mt19937_64& rng, double mean, int n) {
  // failures before the first success: P(s) = (1 - p)^s p, mean (1 - p) / p
  std::geometric_distribution<std::int64_t> geo(1 / (1 + mean));
  std::vector<std::int64_t> s(n);
  for (auto& v : s) v = geo(rng);
  return s;
}

TEST(AvalancheStats, SurvivalFunctionCountsSizesAtLeastS) {
  const std::vector<std::int64_t> sizes{5, 2, 0, 2};
  const auto surv = compute_survival(sizes);
  ASSERT_EQ(surv.size(), 3u);
  EXPECT_EQ(surv[0].size, 0);
  EXPECT_DOUBLE_EQ(surv[0].probability, 1.0);
  EXPECT_EQ(surv[1].size, 2);
  EXPECT_DOUBLE_EQ(surv[1].probability, 0.75);
  EXPECT_EQ(surv[2].size, 5);
  EXPECT_DOUBLE_EQ(surv[2].probability, 0.25);
}

TEST(AvalancheStats, MeanIntervalsCoverTheTrueMean) {
  constexpr double mean = 30;
  std::mt19937_64 rng(77);
  int covered_t = 0, covered_exp = 0;
  constexpr int replicas = 400;
  for (int rep = 0; rep < replicas; ++rep) {
    const auto sizes = geometric_sizes(rng, mean, 100);
    const AvalancheSummary s = summarize_avalanches(sizes, {}, 0.95, 0);  // geometric: from 0
    if (s.mean_ci.lower <= mean && mean <= s.mean_ci.upper) ++covered_t;
    if (s.mean_ci_exponential.lower <= mean && mean <= s.mean_ci_exponential.upper)
      ++covered_exp;
  }
  const double cov_t = static_cast<double>(covered_t) / replicas;
  const double cov_exp = static_cast<double>(covered_exp) / replicas;
  std::printf("[stats] coverage over %d replicas: Student-t %.4f, exponential chi^2 %.4f\n",
              replicas, cov_t, cov_exp);
  EXPECT_GE(cov_t, 0.92);
  EXPECT_LE(cov_t, 0.98);
  EXPECT_GE(cov_exp, 0.92);
  EXPECT_LE(cov_exp, 0.98);
}

TEST(AvalancheStats, SummaryHoldsTheRatesAndTheirIntervals) {
  const std::vector<std::int64_t> sizes{10, 20, 30, 40};
  const std::vector<double> durations{1.0, 2.0, 3.0, 4.0};
  const AvalancheSummary s = summarize_avalanches(sizes, durations);
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean_size, 25);
  EXPECT_NEAR(s.size_sd, std::sqrt(500.0 / 3), 1e-12);
  // t_{0.975, 3} = 3.182446
  EXPECT_NEAR(s.mean_ci.upper - s.mean_size, 3.182446 * std::sqrt(500.0 / 3) / 2, 1e-5);
  EXPECT_DOUBLE_EQ(s.clog_probability_per_grain.estimate, 4.0 / 100);
  // Garwood for 4 counts: [chi2_0.025(8), chi2_0.975(10)] / 2 = [1.089865, 10.241589]
  EXPECT_NEAR(s.clog_probability_per_grain.lower, 1.089865 / 100, 1e-7);
  EXPECT_NEAR(s.clog_probability_per_grain.upper, 10.241589 / 100, 1e-7);
  EXPECT_DOUBLE_EQ(s.mean_duration_s.estimate, 2.5);
  EXPECT_DOUBLE_EQ(s.clog_rate_per_s.estimate, 0.4);
  EXPECT_THROW(summarize_avalanches(std::vector<std::int64_t>{3}), std::invalid_argument);
  EXPECT_THROW(summarize_avalanches(std::vector<std::int64_t>{3, -1}), std::invalid_argument);
  EXPECT_THROW(summarize_avalanches(sizes, std::vector<double>{1.0}), std::invalid_argument);
}

// Few, widely spread sizes (clog_short's 2, 6, 2): the t interval 3.33 +- 5.74 reaches
// below zero; every size is >= 1 grain, so the reported interval starts at 1, says so, and
// keeps the t half-width for the stop rule and the relative error.
TEST(AvalancheStats, MeanIntervalIsCutAtOneGrainAndSaysSo) {
  const std::vector<std::int64_t> sizes{2, 6, 2};
  const AvalancheSummary s = summarize_avalanches(sizes);
  const double half = 4.302653 * std::sqrt(16.0 / 3) / std::sqrt(3.0);  // t_{0.975, 2} sd / sqrt(n)
  EXPECT_NEAR(s.mean_ci_half_width, half, 1e-5);
  EXPECT_LT(s.mean_size - s.mean_ci_half_width, 0);  // the t interval goes negative
  EXPECT_TRUE(s.mean_ci_clamped);
  EXPECT_DOUBLE_EQ(s.mean_ci.lower, 1.0);
  EXPECT_NEAR(s.mean_ci.upper, 10.0 / 3 + half, 1e-5);
  // A sample whose t interval stays above 1 is not touched.
  const AvalancheSummary t = summarize_avalanches(std::vector<std::int64_t>{10, 20, 30, 40});
  EXPECT_FALSE(t.mean_ci_clamped);
  EXPECT_NEAR(t.mean_ci.lower, 25 - t.mean_ci_half_width, 1e-12);
  // Sizes below the floor are refused; a floor of 0 (other data) cuts at 0.
  EXPECT_THROW(summarize_avalanches(std::vector<std::int64_t>{0, 3}), std::invalid_argument);
  const AvalancheSummary z = summarize_avalanches(std::vector<std::int64_t>{0, 6, 0}, {}, 0.95, 0);
  EXPECT_TRUE(z.mean_ci_clamped);
  EXPECT_DOUBLE_EQ(z.mean_ci.lower, 0.0);
}

// The cut never lowers coverage: sizes 1 + geometric with a small mean, n = 3, where the t
// interval often reaches below 1; the cut interval covers the true mean as often.
TEST(AvalancheStats, CutIntervalKeepsTheCoverage) {
  std::mt19937_64 rng(5);
  constexpr double mean = 2.5;  // 1 + geometric(1.5)
  int covered = 0, covered_t = 0, cut = 0;
  constexpr int replicas = 2000;
  for (int rep = 0; rep < replicas; ++rep) {
    auto sizes = geometric_sizes(rng, mean - 1, 3);
    for (auto& v : sizes) v += 1;
    if (std::all_of(sizes.begin(), sizes.end(), [&](auto v) { return v == sizes[0]; })) continue;
    const AvalancheSummary s = summarize_avalanches(sizes);
    const double lo_t = s.mean_size - s.mean_ci_half_width;
    covered_t += lo_t <= mean && mean <= s.mean_ci.upper;
    covered += s.mean_ci.lower <= mean && mean <= s.mean_ci.upper;
    cut += s.mean_ci_clamped;
    EXPECT_GE(s.mean_ci.lower, 1.0);
  }
  EXPECT_EQ(covered, covered_t);
  EXPECT_GT(cut, replicas / 10);  // the case is common at n = 3
}

TEST(AvalancheStats, ExponentialTailRecoversTheScale) {
  constexpr double mean = 30;
  const double true_scale = -1 / std::log(mean / (1 + mean));  // P(S >= s) = q^s
  std::mt19937_64 rng(99);
  const auto big = geometric_sizes(rng, mean, 20000);
  const ExponentialTail t = fit_exponential_tail(big, 40);
  EXPECT_LT(std::abs(t.scale - true_scale), 3 * t.scale_err);
  EXPECT_LT(t.scale_err, 0.02 * true_scale);
  // The error bar over replicas: pulls of unit width.
  std::vector<double> pulls;
  for (int rep = 0; rep < 200; ++rep) {
    const auto sizes = geometric_sizes(rng, mean, 500);
    const ExponentialTail r = fit_exponential_tail(sizes, 20);
    pulls.push_back((r.scale - true_scale) / r.scale_err);
  }
  const PullSummary s = summarize(pulls);
  EXPECT_NEAR(s.mean, 0, 0.25);
  EXPECT_NEAR(s.sd, 1, 0.15);
  std::printf("[stats] tail scale %.3f +- %.3f (true %.3f); pulls mean %.3f, sd %.3f\n", t.scale,
              t.scale_err, true_scale, s.mean, s.sd);
  EXPECT_THROW(fit_exponential_tail(big, 1000000), std::invalid_argument);
}

constexpr double pl_a = 100, pl_rc = 5.0, pl_gamma = 2.0;
constexpr double ex_b = 2.0, ex_a = 0.3;
constexpr double ln_noise = 0.05;

std::vector<MeanSizePoint> power_law_data(std::mt19937_64* rng) {
  std::normal_distribution<double> gauss(0, 1);
  std::vector<MeanSizePoint> pts;
  for (double r = 2.5; r <= 4.61; r += 0.3) {
    double s = pl_a * std::pow(pl_rc - r, -pl_gamma);
    if (rng) s *= std::exp(ln_noise * gauss(*rng));
    pts.push_back({r, s, ln_noise * s});
  }
  return pts;
}

std::vector<MeanSizePoint> exponential_data(std::mt19937_64* rng) {
  std::normal_distribution<double> gauss(0, 1);
  std::vector<MeanSizePoint> pts;
  for (double r = 2.0; r <= 5.01; r += 0.375) {
    double s = ex_b * std::exp(ex_a * r * r);
    if (rng) s *= std::exp(ln_noise * gauss(*rng));
    pts.push_back({r, s, ln_noise * s});
  }
  return pts;
}

TEST(AvalancheStats, NoiseFreeMeanSizeLawsAreRecovered) {
  const PowerLawDivergenceFit pl = fit_power_law_divergence(power_law_data(nullptr));
  EXPECT_NEAR(pl.r_c, pl_rc, 1e-6);
  EXPECT_NEAR(pl.gamma, pl_gamma, 1e-5);
  EXPECT_NEAR(pl.a, pl_a, 1e-4);
  EXPECT_FALSE(pl.r_c_at_bound);
  EXPECT_LT(pl.chi2, 1e-8);
  const ExponentialGrowthFit ex = fit_exponential_growth(exponential_data(nullptr));
  EXPECT_NEAR(ex.a, ex_a, 1e-12);
  EXPECT_NEAR(ex.b, ex_b, 1e-11);
  EXPECT_LT(ex.chi2, 1e-18);
}

TEST(AvalancheStats, MeanSizeLawPullsHaveUnitWidth) {
  std::mt19937_64 rng(31415);
  std::vector<double> pull_rc, pull_gamma, pull_a, pull_ex_a, pull_ex_b;
  for (int rep = 0; rep < 200; ++rep) {
    const PowerLawDivergenceFit pl = fit_power_law_divergence(power_law_data(&rng));
    pull_rc.push_back((pl.r_c - pl_rc) / pl.r_c_err);
    pull_gamma.push_back((pl.gamma - pl_gamma) / pl.gamma_err);
    const ExponentialGrowthFit ex = fit_exponential_growth(exponential_data(&rng));
    pull_ex_a.push_back((ex.a - ex_a) / ex.a_err);
    pull_ex_b.push_back((ex.b - ex_b) / ex.b_err);
  }
  for (const auto* pulls : {&pull_rc, &pull_gamma, &pull_ex_a, &pull_ex_b}) {
    const PullSummary s = summarize(*pulls);
    EXPECT_NEAR(s.mean, 0, 0.3);
    EXPECT_NEAR(s.sd, 1, 0.2);
    std::printf("[stats] <s>(R) pulls (R_c, gamma, a, B in turn): mean %.3f, sd %.3f\n", s.mean,
                s.sd);
  }
}

TEST(AvalancheStats, TheRightLawWinsOnDataFromEach) {
  std::mt19937_64 rng(271828);
  const MeanSizeLawFits on_power = fit_mean_size_laws(power_law_data(&rng));
  EXPECT_GT(on_power.power_law.p_value, 0.01);
  EXPECT_LT(on_power.exponential.p_value, 1e-4);
  EXPECT_NE(on_power.summary.find("power-law divergence fits better"), std::string::npos)
      << on_power.summary;
  const MeanSizeLawFits on_exp = fit_mean_size_laws(exponential_data(&rng));
  EXPECT_GT(on_exp.exponential.p_value, 0.01);
  EXPECT_LT(std::abs(on_exp.exponential.a - ex_a), 3 * on_exp.exponential.a_err);
  std::printf("[stats] on power-law data: %s\n[stats] on exp(aR^2) data: %s\n",
              on_power.summary.c_str(), on_exp.summary.c_str());
}

// ---------------------------------------------------------------- comparison tests

TEST(CompareStats, WelchMatchesTablesAndSatterthwaite) {
  // se 1 and 1 with 5 dof each: nu = 2^2 / (1/5 + 1/5) = 10; t_{0.975,10} = 2.228139.
  const WelchTest w = welch_test(2.228139 * std::sqrt(2.0), 1, 5, 0, 1, 5);
  EXPECT_NEAR(w.dof, 10, 1e-12);
  EXPECT_NEAR(w.p_value, 0.05, 1e-6);
  EXPECT_NEAR(w.z, 2.228139, 1e-6);
  // Unequal errors: nu = (1 + 4)^2 / (1/9 + 16/9) = 225/17.
  EXPECT_NEAR(welch_test(10, 1, 9, 7, 2, 9).dof, 225.0 / 17, 1e-12);
  // Unknown degrees of freedom: the normal limit, z_{0.975} = 1.959964.
  const WelchTest n = welch_test(1.959964, 0.6, unknown_dof, 0, 0.8, 20);
  EXPECT_TRUE(std::isinf(n.dof));
  EXPECT_NEAR(n.p_value, 0.05, 1e-6);
  EXPECT_THROW(welch_test(1, 0, 3, 2, 0, 3), std::invalid_argument);
}

TEST(CompareStats, WelchPValuesAreUniformUnderTheNull) {
  // Small samples of unequal variance: the normal limit would give ~9 % below 0.05.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> ga(3, 1), gb(3, 3);
  std::vector<double> p;
  for (int rep = 0; rep < 4000; ++rep) {
    std::vector<double> a(5), b(12);
    for (auto& v : a) v = ga(rng);
    for (auto& v : b) v = gb(rng);
    p.push_back(welch_test(a, b).p_value);
  }
  EXPECT_GT(uniformity_p(p), 0.01);
  EXPECT_NEAR(fraction_at_most(p, 0.05), 0.05, 0.01);
}

TEST(CompareStats, ProfilesCombineChi2AndFindTheWorstPoint) {
  const std::vector<double> a{1, 2, 3, NAN}, b{1, 2, 5, 4}, e{1, 1, 1, 1};
  const ProfileComparison pc = compare_profiles(a, e, b, e);
  EXPECT_DOUBLE_EQ(pc.chi2, 2.0);
  EXPECT_EQ(pc.ndf, 3);
  EXPECT_NEAR(pc.p_value, 0.5724067, 1e-6);  // P(chi^2_3 >= 2)
  EXPECT_EQ(pc.worst_index, 2);
  EXPECT_NEAR(pc.worst_pull, -std::sqrt(2.0), 1e-12);
  EXPECT_EQ(pc.skipped, 1);
  EXPECT_THROW(compare_profiles(a, e, std::vector<double>{1}, e), std::invalid_argument);
  // Under the null the p-values are uniform.
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0, 1);
  std::vector<double> p;
  for (int rep = 0; rep < 2000; ++rep) {
    std::vector<double> x(12), y(12), ex(12, 0.5), ey(12, 2.0);
    for (int i = 0; i < 12; ++i) {
      x[i] = 0.5 * g(rng);
      y[i] = 2.0 * g(rng);
    }
    p.push_back(compare_profiles(x, ex, y, ey).p_value);
  }
  EXPECT_GT(uniformity_p(p), 0.01);
}

// Gnedenko-Korolyuk: for equal sizes n, P(D >= k/n) = 2 sum_j (-1)^{j+1} C(2n, n - j k) / C(2n, n).
double gnedenko_korolyuk(int n, int k) {
  auto log_choose = [](int a, int b) {
    return std::lgamma(a + 1.0) - std::lgamma(b + 1.0) - std::lgamma(a - b + 1.0);
  };
  double sum = 0;
  for (int j = 1; n - j * k >= 0; ++j)
    sum += (j % 2 ? 1 : -1) * std::exp(log_choose(2 * n, n - j * k) - log_choose(2 * n, n));
  return std::min(1.0, 2 * sum);
}

TEST(CompareStats, KolmogorovSmirnovExactValues) {
  // scipy.stats.ks_2samp([1,2,3], [4,5,6]) = (1.0, 0.1): 2 of the C(6,3) = 20 paths.
  const KsTest t = ks_two_sample(std::vector<double>{1, 2, 3}, std::vector<double>{4, 5, 6});
  EXPECT_DOUBLE_EQ(t.d, 1.0);
  EXPECT_TRUE(t.exact);
  EXPECT_NEAR(t.p_value, 0.1, 1e-14);
  // Interleaved samples: D = 1/2 is the smallest possible for 2 vs 2, so p = 1.
  EXPECT_NEAR(ks_two_sample(std::vector<double>{1, 3}, std::vector<double>{2, 4}).p_value, 1,
              1e-14);
  // Equal sizes against the closed form, for every attainable D.
  for (int n : {5, 10, 40}) {
    for (int k = 1; k <= n; ++k) {
      // a = 0..n-1, b shifted by k: D = k / n.
      std::vector<double> a(n), b(n);
      for (int i = 0; i < n; ++i) {
        a[i] = i;
        b[i] = i + k - 0.5;
      }
      const KsTest ks = ks_two_sample(a, b);
      ASSERT_NEAR(ks.d, static_cast<double>(k) / n, 1e-12);
      EXPECT_NEAR(ks.p_value, gnedenko_korolyuk(n, k), 1e-10) << "n = " << n << ", k = " << k;
    }
  }
  // Ties (integer sizes): D is taken after all copies of a value.
  const KsTest tied =
      ks_two_sample(std::vector<double>{1, 1, 2, 2}, std::vector<double>{1, 1, 2, 2});
  EXPECT_DOUBLE_EQ(tied.d, 0.0);
  EXPECT_DOUBLE_EQ(tied.p_value, 1.0);
}

TEST(CompareStats, KolmogorovDistributionTable) {
  // Critical values of the Kolmogorov distribution: Q(1.22385) = 0.10, Q(1.35810) = 0.05,
  // Q(1.62762) = 0.01; Q(0.5) = 0.963945, Q(1) = 0.270000.
  EXPECT_NEAR(kolmogorov_survival(1.22385), 0.10, 2e-5);
  EXPECT_NEAR(kolmogorov_survival(1.35810), 0.05, 2e-5);
  EXPECT_NEAR(kolmogorov_survival(1.62762), 0.01, 2e-5);
  EXPECT_NEAR(kolmogorov_survival(0.5), 0.963945, 1e-6);
  EXPECT_NEAR(kolmogorov_survival(1.0), 0.270000, 1e-6);
  // The two series agree where they meet.
  EXPECT_NEAR(kolmogorov_survival(1.18 - 1e-12), kolmogorov_survival(1.18), 1e-12);
  // Asymptotic branch with Stephens' correction against the exact closed form (n = 200).
  for (int k : {20, 27, 35}) {
    std::vector<double> a(200), b(200);
    for (int i = 0; i < 200; ++i) {
      a[i] = i;
      b[i] = i + k - 0.5;
    }
    const KsTest ks = ks_two_sample(a, b);
    EXPECT_FALSE(ks.exact);
    EXPECT_NEAR(ks.p_value / gnedenko_korolyuk(200, k), 1, 0.15) << "k = " << k;
  }
}

TEST(CompareStats, KolmogorovSmirnovPValuesUnderTheNull) {
  // Exact (20 vs 25) and asymptotic (150 vs 150): P(p <= alpha) <= alpha, and close to it.
  std::mt19937_64 rng(42);
  std::exponential_distribution<double> expo(1.0);
  for (auto [m, n] : {std::pair{20, 25}, std::pair{150, 150}}) {
    std::vector<double> p;
    for (int rep = 0; rep < 2000; ++rep) {
      std::vector<double> a(m), b(n);
      for (auto& v : a) v = expo(rng);
      for (auto& v : b) v = expo(rng);
      p.push_back(ks_two_sample(a, b).p_value);
    }
    for (double alpha : {0.01, 0.05, 0.2, 0.5}) {
      const double f = fraction_at_most(p, alpha);
      const double sigma = std::sqrt(alpha * (1 - alpha) / 2000);
      EXPECT_LE(f, alpha + 3 * sigma) << m << " vs " << n << ", alpha " << alpha;
      EXPECT_GE(f, 0.6 * alpha - 3 * sigma) << m << " vs " << n << ", alpha " << alpha;
    }
  }
  // And it detects a real difference: means 1 and 2 in 150 vs 150.
  std::exponential_distribution<double> slow(0.5);
  std::vector<double> a(150), b(150);
  for (auto& v : a) v = expo(rng);
  for (auto& v : b) v = slow(rng);
  EXPECT_LT(ks_two_sample(a, b).p_value, 0.01);
}

TEST(CompareStats, GarwoodAndClopperPearsonIntervals) {
  const Interval k0 = poisson_interval(0);
  EXPECT_DOUBLE_EQ(k0.lower, 0);
  EXPECT_NEAR(k0.upper, 3.688879, 1e-6);  // -ln(0.025)
  const Interval k10 = poisson_interval(10);
  EXPECT_NEAR(k10.lower, 4.795389, 1e-6);
  EXPECT_NEAR(k10.upper, 18.390356, 1e-6);
  // Clopper-Pearson: 5/10 -> [0.187086, 0.812914]; 0/10 -> [0, 1 - 0.025^{1/10}].
  const Interval b5 = binomial_interval(5, 10);
  EXPECT_NEAR(b5.lower, 0.187086, 1e-6);
  EXPECT_NEAR(b5.upper, 0.812914, 1e-6);
  const Interval b0 = binomial_interval(0, 10);
  EXPECT_DOUBLE_EQ(b0.lower, 0);
  EXPECT_NEAR(b0.upper, 1 - std::pow(0.025, 0.1), 1e-10);
  const Interval b10 = binomial_interval(10, 10);
  EXPECT_NEAR(b10.lower, std::pow(0.025, 0.1), 1e-10);
  EXPECT_DOUBLE_EQ(b10.upper, 1);
  EXPECT_THROW(binomial_interval(11, 10), std::invalid_argument);
  EXPECT_THROW(poisson_interval(-1), std::invalid_argument);
  // Coverage of the Garwood interval is at least nominal (here mean 3.2).
  std::mt19937_64 rng(3);
  std::poisson_distribution<std::int64_t> pois(3.2);
  int covered = 0;
  for (int rep = 0; rep < 2000; ++rep) {
    const Interval ci = poisson_interval(pois(rng));
    if (ci.lower <= 3.2 && 3.2 <= ci.upper) ++covered;
  }
  EXPECT_GE(covered / 2000.0, 0.95 - 3 * std::sqrt(0.05 * 0.95 / 2000));
}

TEST(CompareStats, PoissonRatesByTheConditionalBinomialTest) {
  // 0 vs 10 in equal exposures: p = 2 * 0.5^10.
  const RateComparison r = compare_poisson_rates(0, 1.0, 10, 1.0);
  EXPECT_NEAR(r.p_value, 2 * std::pow(0.5, 10), 1e-12);
  EXPECT_DOUBLE_EQ(r.ratio.estimate, 0);
  EXPECT_DOUBLE_EQ(r.ratio.lower, 0);
  const double pu = 1 - std::pow(0.025, 0.1);
  EXPECT_NEAR(r.ratio.upper, pu / (1 - pu), 1e-10);
  EXPECT_DOUBLE_EQ(compare_poisson_rates(10, 2.0, 5, 1.0).p_value, 1.0);  // equal rates
  EXPECT_LT(compare_poisson_rates(100, 1.0, 50, 1.0).p_value, 1e-4);
  EXPECT_THROW(compare_poisson_rates(1, 0.0, 1, 1.0), std::invalid_argument);
  // Under the null (rates equal, exposures 1 and 2) the test holds its level.
  std::mt19937_64 rng(11);
  std::poisson_distribution<std::int64_t> pa(30), pb(60);
  std::vector<double> p;
  for (int rep = 0; rep < 4000; ++rep) p.push_back(compare_poisson_rates(pa(rng), 1, pb(rng), 2).p_value);
  for (double alpha : {0.05, 0.2}) {
    const double f = fraction_at_most(p, alpha);
    EXPECT_LE(f, alpha + 3 * std::sqrt(alpha * (1 - alpha) / 4000));
    EXPECT_GE(f, 0.6 * alpha);
  }
}

TEST(CompareStats, FieldsRmsAndMaxIgnoringNaN) {
  // 3 x 2 grid, row-major (x fastest); the NaN cell would hold the largest difference.
  const std::vector<double> a{1, 2, 3, 4, 5, NAN}, b{1, 2, 1, 4, 4, 100};
  const FieldComparison f = compare_fields(a, b, 3, 2);
  EXPECT_EQ(f.cells, 5);
  EXPECT_EQ(f.skipped, 1);
  EXPECT_DOUBLE_EQ(f.max_abs, 2);
  EXPECT_EQ(f.max_ix, 2);
  EXPECT_EQ(f.max_iy, 0);
  EXPECT_NEAR(f.rms, std::sqrt((4.0 + 1.0) / 5), 1e-15);
  EXPECT_THROW(compare_fields(a, b, 2, 2), std::invalid_argument);
}

}  // namespace
}  // namespace hopper
