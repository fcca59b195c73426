// Clogging statistics (physics.md §6.6) from the avalanche sizes s_i and, optionally, the
// avalanches' durations (s). An avalanche is whole (measure/clogging.hpp, issue 23): every
// grain that left between an unclogging and the next clog, the post-unclog transient
// included, so the observer's sizes are >= 1 (an unclogging with no exit is a retry, not an
// avalanche of size 0); other data may set the smallest possible size (min_size) to 0.
//
// Mean size and its 95 % confidence interval. Two are computed:
//  - Student-t on the mean: <s> +- t_{0.975, n-1} sd / sqrt(n). This is the reported one:
//    it assumes only a finite variance (the central limit theorem), so it stays right if
//    the size distribution is not exponential (near a clogging transition it is not); its
//    coverage is tested on geometric (discrete exponential) data. With few, widely spread
//    sizes its lower end can fall below the smallest possible size (clog_short: 2, 6, 2
//    gives [-2.4, 9.1]); every size is >= min_size, so the true mean is too, and the
//    interval is cut there (mean_ci_clamped): the cut interval holds the true mean exactly
//    when the t interval does, so its coverage is unchanged (physics.md §6.6). The stop
//    rule and the relative error use the t half-width (mean_ci_half_width), not the cut.
//  - the chi^2 interval of an exponential's mean: [2 n <s> / chi^2_{0.975}(2n),
//    2 n <s> / chi^2_{0.025}(2n)], exact for exponential sizes and asymmetric, so better
//    for small n when the sizes are exponential. A large disagreement between the two
//    says the data are skewed beyond exponential or n is small.
// Survival function: P(S >= s) = #{s_i >= s} / n at each distinct size.
// Exponential tail: ln P(S >= s) = -(s - s0)/s_tail for s >= s0. For integer sizes this is
// the geometric law P(S >= s | S >= s0) = q^{s - s0}, q = exp(-1/s_tail), fitted by maximum
// likelihood (memorylessness: the excesses s_i - s0 of the tail have mean m = q / (1 - q)),
// so s_tail = 1 / ln(1 + 1/m) with error s_tail^2 / sqrt(M m (m + 1)) (M tail sizes). This
// uses every tail size once; a least-squares line through ln P would weight correlated
// points as if independent and understate the error.
// Clogging probability per escaped grain: p = N_clogs / sum(s_i) (each avalanche ends in a
// clog, so N_clogs = n), with the exact Garwood (Poisson) interval of N_clogs divided by
// the exposure sum(s_i), every escaped grain (whole sizes: a transient's grains too). The geometric maximum-likelihood estimate N / (sum(s) + N) differs
// from it by O(p^2).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace hopper {

struct ConfidenceInterval {
  double estimate = 0, lower = 0, upper = 0;
  double confidence = 0.95;
};

struct SurvivalPoint {
  std::int64_t size = 0;
  double probability = 0;  // P(S >= size)
};

struct ExponentialTail {
  std::int64_t tail_start = 0;  // s0
  int tail_count = 0;           // M: sizes >= s0
  double scale = 0, scale_err = 0;  // s_tail (grains)
};

struct AvalancheSummary {
  int count = 0;                      // n avalanches (= clogs)
  double mean_size = 0;               // <s> (grains)
  double size_sd = 0;                 // sample standard deviation (n - 1)
  ConfidenceInterval mean_ci;         // reported: Student-t, 95 %, lower end >= min_size
  double mean_ci_half_width = 0;      // t_{0.975, n-1} sd / sqrt(n), before any cut
  bool mean_ci_clamped = false;       // the t interval's lower end was below min_size
  ConfidenceInterval mean_ci_exponential;  // chi^2 interval of an exponential mean, 95 %
  std::vector<SurvivalPoint> survival;
  ConfidenceInterval clog_probability_per_grain;  // N / sum(s), Garwood / sum(s)
  // From the durations, when given (else count 0): mean flow duration (Student-t) and the
  // clogging rate per second of flow N / sum(T) with its Garwood interval.
  ConfidenceInterval mean_duration_s;
  ConfidenceInterval clog_rate_per_s;
};

// Throws std::invalid_argument for fewer than 2 sizes, a size below min_size (>= 0), all
// sizes zero, or durations of the wrong length or not positive. durations_s may be empty.
AvalancheSummary summarize_avalanches(std::span<const std::int64_t> sizes,
                                      std::span<const double> durations_s = {},
                                      double confidence = 0.95, std::int64_t min_size = 1);

// P(S >= s) at each distinct size, ascending.
std::vector<SurvivalPoint> compute_survival(std::span<const std::int64_t> sizes);

// Geometric (discrete exponential) tail fit over sizes >= tail_start (see above). Throws
// std::invalid_argument with fewer than 2 sizes in the tail or a tail of all-equal sizes.
ExponentialTail fit_exponential_tail(std::span<const std::int64_t> sizes,
                                     std::int64_t tail_start);

// Mean avalanche size against R = D/d.
struct MeanSizePoint {
  double r = 0;          // D / d
  double mean_size = 0;  // <s> (> 0)
  double error = 0;      // 1-sigma error of <s> (> 0)
};

// Both laws are fitted to ln<s> with sigma_ln = error / <s> (first order), so their chi^2
// are directly comparable: the law with the acceptable p-value (and the lower chi^2/ndf)
// is the one that describes the data.
//
// (a) divergence at R_c: <s> = A (R_c - R)^{-gamma}, i.e. ln<s> = ln A - gamma ln(R_c - R),
// weighted nonlinear least squares in (ln A, R_c, gamma) with R_c > max R: for fixed R_c
// the fit is linear, so chi^2 is minimised over R_c alone (scan + golden section), and
// the errors come from the full 3x3 covariance (J^T W J)^{-1} at the minimum.
struct PowerLawDivergenceFit {
  double a = 0, a_err = 0;
  double r_c = 0, r_c_err = 0;
  double gamma = 0, gamma_err = 0;
  double chi2 = 0;
  int ndf = 0;
  double p_value = 0;
  bool r_c_at_bound = false;  // the minimum ran to the scan's edge: no divergence seen
};

// (b) <s> = B exp(a R^2): ln<s> = ln B + a R^2, weighted linear least squares.
struct ExponentialGrowthFit {
  double b = 0, b_err = 0;
  double a = 0, a_err = 0;
  double chi2 = 0;
  int ndf = 0;
  double p_value = 0;
};

struct MeanSizeLawFits {
  PowerLawDivergenceFit power_law;  // needs >= 4 points (else ndf = 0 and p_value NaN)
  ExponentialGrowthFit exponential;
  std::string summary;  // which law fits, in one line
};

// Throws std::invalid_argument for fewer than 3 points, non-positive <s> or errors.
PowerLawDivergenceFit fit_power_law_divergence(std::span<const MeanSizePoint> points);
ExponentialGrowthFit fit_exponential_growth(std::span<const MeanSizePoint> points);
MeanSizeLawFits fit_mean_size_laws(std::span<const MeanSizePoint> points);

}  // namespace hopper
