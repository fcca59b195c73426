// The statistical tests of the comparison tool. Each returns its statistic, a p-value
// (two-sided unless stated) and a one-line human summary. Units are the caller's; the
// tests are unit-free as long as both sides use the same unit.
//
// - Welch's t-test for two means with standard errors: t = (a - b) / sqrt(ea^2 + eb^2),
//   effective degrees of freedom by Welch-Satterthwaite
//   nu = (ea^2 + eb^2)^2 / (ea^4 / nu_a + eb^4 / nu_b), nu_a, nu_b the degrees of freedom
//   of each standard error (n - 1, or blocks - 1 for block averages). When either is
//   unknown (infinite) the normal limit is used. The z-score |a - b| / sqrt(ea^2 + eb^2)
//   is reported too.
// - Profiles point by point: chi^2 = sum (a_i - b_i)^2 / (ea_i^2 + eb_i^2) over the points
//   where both are finite, ndf = that count, p = P(chi^2_ndf >= chi^2), and the point with
//   the largest |pull|.
// - Two-sample Kolmogorov-Smirnov: D = max |F_a - F_b| of the empirical CDFs (ties handled:
//   D is taken between distinct values). p = P(D >= D_obs) exactly (lattice-path count,
//   Hodges 1958) when n_a * n_b <= 10000, else the asymptotic Kolmogorov series
//   Q(lambda) = 2 sum_k (-1)^{k-1} exp(-2 k^2 lambda^2) with Stephens' small-sample
//   correction lambda = (sqrt(n_e) + 0.12 + 0.11 / sqrt(n_e)) D, n_e = n_a n_b / (n_a + n_b).
//   Both assume continuous data; with ties (integer avalanche sizes) p is conservative.
// - Rates: Garwood's exact Poisson interval for a count k,
//   [chi^2_{alpha/2}(2k)/2, chi^2_{1-alpha/2}(2k+2)/2]; two Poisson rates k1/t1, k2/t2 by the
//   conditional binomial test (given k1 + k2, k1 ~ Binomial(k1 + k2, t1 / (t1 + t2)) when
//   the rates are equal; two-sided p = min(1, 2 min(P(X <= k1), P(X >= k1)))), with the
//   rate ratio and its interval from the Clopper-Pearson interval of that binomial; and the
//   Clopper-Pearson binomial interval [B_{alpha/2}(k, n-k+1), B_{1-alpha/2}(k+1, n-k)]
//   (beta quantiles). Clopper-Pearson rather than Wilson: like Garwood it inverts the exact
//   tails, so its coverage is never below the nominal level, which matters at the small
//   counts (clogs, rare events) the comparisons see.
// - Fields: RMS and max |a - b| over the cells where both grids are finite (NaN marks an
//   empty cell), with the cell of the max. Grids are row-major: cell (ix, iy) at
//   index iy * nx + ix.
#pragma once
#include <cstdint>
#include <limits>
#include <span>
#include <string>

namespace hopper {

struct WelchTest {
  double difference = 0;  // a - b
  double stderr_ = 0;     // sqrt(ea^2 + eb^2)
  double t = 0;           // difference / stderr_
  double dof = 0;         // effective degrees of freedom; infinity = normal limit
  double p_value = 0;
  double z = 0;           // |a - b| / sqrt(ea^2 + eb^2)
  std::string summary;
};

constexpr double unknown_dof = std::numeric_limits<double>::infinity();

// Throws std::invalid_argument when both errors are zero or any error is negative.
WelchTest welch_test(double mean_a, double stderr_a, double dof_a, double mean_b,
                     double stderr_b, double dof_b);
// From two samples (each >= 2 values): their means, standard errors and n - 1.
WelchTest welch_test(std::span<const double> a, std::span<const double> b);

struct ProfileComparison {
  double chi2 = 0;
  int ndf = 0;             // points compared
  double p_value = 0;      // NaN if no point could be compared
  int worst_index = -1;    // index of the largest |pull|, -1 if none
  double worst_pull = 0;   // (a - b) / sqrt(ea^2 + eb^2) there
  int skipped = 0;         // points with a non-finite value or zero combined error
  std::string summary;
};

// All four spans of equal length (throws std::invalid_argument otherwise).
ProfileComparison compare_profiles(std::span<const double> a, std::span<const double> err_a,
                                   std::span<const double> b, std::span<const double> err_b);

struct KsTest {
  double d = 0;        // max |F_a - F_b|
  double p_value = 0;
  bool exact = false;  // lattice-path count (true) or asymptotic series (false)
  int n_a = 0, n_b = 0;
  std::string summary;
};

// Throws std::invalid_argument if a sample is empty or holds NaN.
KsTest ks_two_sample(std::span<const double> a, std::span<const double> b);

// Q_KS(lambda) = P(sqrt(n) D > lambda) for n -> infinity (one sample), the Kolmogorov
// distribution's survival function.
double kolmogorov_survival(double lambda);

struct Interval {
  double estimate = 0, lower = 0, upper = 0;
  double confidence = 0.95;
};

// Garwood interval for the mean of a Poisson count.
Interval poisson_interval(std::int64_t count, double confidence = 0.95);
// Clopper-Pearson interval for a binomial probability (estimate k / n).
Interval binomial_interval(std::int64_t successes, std::int64_t trials,
                           double confidence = 0.95);

struct RateComparison {
  double rate_a = 0, rate_b = 0;  // count / exposure
  Interval ratio;                 // rate_a / rate_b with its interval
  double p_value = 0;             // conditional binomial test of equal rates
  std::string summary;
};

// Exposures (time, grains, ...) must be positive; counts >= 0.
RateComparison compare_poisson_rates(std::int64_t count_a, double exposure_a,
                                     std::int64_t count_b, double exposure_b,
                                     double confidence = 0.95);

struct FieldComparison {
  double rms = 0;      // sqrt(mean (a - b)^2) over compared cells
  double max_abs = 0;  // max |a - b|
  int max_ix = -1, max_iy = -1;
  int cells = 0;       // compared
  int skipped = 0;     // cells with NaN in either grid
  std::string summary;
};

// a and b of size nx * ny (throws std::invalid_argument otherwise).
FieldComparison compare_fields(std::span<const double> a, std::span<const double> b, int nx,
                               int ny);

}  // namespace hopper
