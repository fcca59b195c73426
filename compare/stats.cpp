#include "compare/stats.hpp"
#include "measure/stats.hpp"

#include <algorithm>
#include <boost/math/distributions/beta.hpp>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace hopper {

namespace {

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_v = std::numeric_limits<double>::infinity();

void check_confidence(double confidence, const char* what) {
  if (!(confidence > 0 && confidence < 1))
    throw std::invalid_argument(
        fmt::format("{}: confidence must be in (0, 1), got {}", what, confidence));
}

const char* verdict(double p) {
  if (std::isnan(p)) return "nothing compared";
  if (p < 0.001) return "differ (p < 0.001)";
  if (p < 0.01) return "differ (p < 0.01)";
  if (p < 0.05) return "differ weakly (p < 0.05)";
  return "agree (p >= 0.05)";
}

double two_sided_normal_p(double z) { return std::erfc(std::abs(z) / std::numbers::sqrt2); }

void mean_and_stderr(std::span<const double> x, double& mean, double& se) {
  if (x.size() < 2)
    throw std::invalid_argument(
        fmt::format("welch_test: each sample needs at least 2 values, got {}", x.size()));
  const MeanError e = hopper::mean_and_stderr(x);  // measure/stats: the one rule
  mean = e.mean, se = e.stderr_;
}

// P(D >= D_obs) under the null for samples of sizes m and n, no ties: the fraction of the
// C(m + n, m) equally likely lattice paths from (0, 0) to (m, n) that reach a point with
// |i n - j m| >= d_num (D = d_num / (m n)). Counts stay below C(200, 100) ~ 1e59 for
// m n <= 10000, well inside a double.
double ks_exact_p(std::int64_t m, std::int64_t n, std::int64_t d_num) {
  std::vector<double> inside(n + 1, 0.0), all(n + 1, 0.0);
  for (std::int64_t i = 0; i <= m; ++i) {
    for (std::int64_t j = 0; j <= n; ++j) {
      const bool ok = std::abs(i * n - j * m) < d_num;
      if (i == 0 && j == 0) {
        inside[0] = ok ? 1 : 0;
        all[0] = 1;
        continue;
      }
      const double left_in = j > 0 ? inside[j - 1] : 0, left_all = j > 0 ? all[j - 1] : 0;
      // inside[j] still holds row i - 1 here (the step from below).
      inside[j] = ok ? inside[j] + left_in : 0;
      all[j] = all[j] + left_all;
    }
  }
  return std::clamp(1 - inside[n] / all[n], 0.0, 1.0);
}

}  // namespace

WelchTest welch_test(double mean_a, double stderr_a, double dof_a, double mean_b,
                     double stderr_b, double dof_b) {
  if (!(stderr_a >= 0) || !(stderr_b >= 0) || stderr_a + stderr_b == 0)
    throw std::invalid_argument(fmt::format(
        "welch_test: standard errors must be >= 0 and not both 0, got {} and {}", stderr_a,
        stderr_b));
  if (!(dof_a > 0) || !(dof_b > 0))
    throw std::invalid_argument(fmt::format(
        "welch_test: degrees of freedom must be positive (infinity if unknown), got {} and {}",
        dof_a, dof_b));
  WelchTest w;
  const double va = stderr_a * stderr_a, vb = stderr_b * stderr_b;
  w.difference = mean_a - mean_b;
  w.stderr_ = std::sqrt(va + vb);
  w.t = w.difference / w.stderr_;
  w.z = std::abs(w.t);
  if (std::isinf(dof_a) || std::isinf(dof_b)) {
    w.dof = inf_v;
    w.p_value = two_sided_normal_p(w.t);
  } else {
    w.dof = (va + vb) * (va + vb) / (va * va / dof_a + vb * vb / dof_b);
    w.p_value = 2 * boost::math::cdf(boost::math::complement(boost::math::students_t(w.dof),
                                                             std::abs(w.t)));
  }
  w.summary = fmt::format("means {:.6g} and {:.6g}: difference {:.3g} +- {:.3g}, t = {:.3g} "
                          "({} dof), p = {:.3g}: {}",
                          mean_a, mean_b, w.difference, w.stderr_, w.t,
                          std::isinf(w.dof) ? std::string("normal limit, inf")
                                            : fmt::format("{:.1f}", w.dof),
                          w.p_value, verdict(w.p_value));
  return w;
}

WelchTest welch_test(std::span<const double> a, std::span<const double> b) {
  double ma = 0, sa = 0, mb = 0, sb = 0;
  mean_and_stderr(a, ma, sa);
  mean_and_stderr(b, mb, sb);
  return welch_test(ma, sa, static_cast<double>(a.size() - 1), mb, sb,
                    static_cast<double>(b.size() - 1));
}

ProfileComparison compare_profiles(std::span<const double> a, std::span<const double> err_a,
                                   std::span<const double> b, std::span<const double> err_b) {
  if (a.size() != b.size() || a.size() != err_a.size() || a.size() != err_b.size())
    throw std::invalid_argument(fmt::format(
        "compare_profiles: lengths differ (a {}, err_a {}, b {}, err_b {})", a.size(),
        err_a.size(), b.size(), err_b.size()));
  ProfileComparison pc;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double var = err_a[i] * err_a[i] + err_b[i] * err_b[i];
    if (!std::isfinite(a[i]) || !std::isfinite(b[i]) || !std::isfinite(var) || !(var > 0)) {
      ++pc.skipped;
      continue;
    }
    const double pull = (a[i] - b[i]) / std::sqrt(var);
    pc.chi2 += pull * pull;
    ++pc.ndf;
    if (pc.worst_index < 0 || std::abs(pull) > std::abs(pc.worst_pull)) {
      pc.worst_index = static_cast<int>(i);
      pc.worst_pull = pull;
    }
  }
  pc.p_value = chi2_survival(pc.chi2, pc.ndf);  // NaN for ndf 0
  pc.summary = fmt::format("profiles: chi2/ndf = {:.3g}/{}, p = {:.3g}, worst point {} "
                           "(pull {:.3g}){}: {}",
                           pc.chi2, pc.ndf, pc.p_value, pc.worst_index, pc.worst_pull,
                           pc.skipped ? fmt::format(", {} points skipped", pc.skipped) : "",
                           verdict(pc.p_value));
  return pc;
}

double kolmogorov_survival(double lambda) {
  if (!(lambda > 0)) return 1;
  if (lambda < 1.18) {
    // Jacobi's theta form converges fast for small lambda:
    // 1 - Q = sqrt(2 pi) / lambda * sum_k exp(-(2k - 1)^2 pi^2 / (8 lambda^2)).
    const double x = std::numbers::pi * std::numbers::pi / (8 * lambda * lambda);
    double sum = 0;
    for (int k = 1; k <= 20; ++k) sum += std::exp(-(2 * k - 1) * (2 * k - 1) * x);
    return std::clamp(1 - std::sqrt(2 * std::numbers::pi) / lambda * sum, 0.0, 1.0);
  }
  double sum = 0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    sum += (k % 2 == 1 ? 1 : -1) * term;
    if (term < 1e-17) break;
  }
  return std::clamp(2 * sum, 0.0, 1.0);
}

KsTest ks_two_sample(std::span<const double> a, std::span<const double> b) {
  if (a.empty() || b.empty())
    throw std::invalid_argument(fmt::format("ks_two_sample: empty sample ({} and {} values)",
                                            a.size(), b.size()));
  std::vector<double> sa(a.begin(), a.end()), sb(b.begin(), b.end());
  if (std::any_of(sa.begin(), sa.end(), [](double v) { return std::isnan(v); }) ||
      std::any_of(sb.begin(), sb.end(), [](double v) { return std::isnan(v); }))
    throw std::invalid_argument("ks_two_sample: NaN in a sample");
  std::sort(sa.begin(), sa.end());
  std::sort(sb.begin(), sb.end());
  const auto m = static_cast<std::int64_t>(sa.size()), n = static_cast<std::int64_t>(sb.size());
  // Walk the merged values; compare the CDFs only after all copies of a value (ties).
  std::int64_t i = 0, j = 0, d_num = 0;
  while (i < m || j < n) {
    const double v = j >= n || (i < m && sa[i] <= sb[j]) ? sa[i] : sb[j];
    while (i < m && sa[i] == v) ++i;
    while (j < n && sb[j] == v) ++j;
    d_num = std::max(d_num, std::abs(i * n - j * m));
  }
  KsTest ks;
  ks.n_a = static_cast<int>(m);
  ks.n_b = static_cast<int>(n);
  ks.d = static_cast<double>(d_num) / static_cast<double>(m * n);
  ks.exact = m * n <= 10000;
  if (ks.exact) {
    ks.p_value = ks_exact_p(m, n, d_num);
  } else {
    const double ne = static_cast<double>(m) * static_cast<double>(n) / static_cast<double>(m + n);
    const double sq = std::sqrt(ne);
    ks.p_value = kolmogorov_survival((sq + 0.12 + 0.11 / sq) * ks.d);
  }
  ks.summary = fmt::format("Kolmogorov-Smirnov ({} vs {} values): D = {:.4g}, p = {:.3g} ({}): {}",
                           m, n, ks.d, ks.p_value, ks.exact ? "exact" : "asymptotic",
                           verdict(ks.p_value));
  return ks;
}

Interval poisson_interval(std::int64_t count, double confidence) {
  check_confidence(confidence, "poisson_interval");
  if (count < 0)
    throw std::invalid_argument(fmt::format("poisson_interval: negative count {}", count));
  const PoissonBounds g = garwood_bounds(count, confidence);  // measure/stats: the one rule
  return {static_cast<double>(count), g.lower, g.upper, confidence};
}

Interval binomial_interval(std::int64_t successes, std::int64_t trials, double confidence) {
  check_confidence(confidence, "binomial_interval");
  if (trials <= 0 || successes < 0 || successes > trials)
    throw std::invalid_argument(fmt::format(
        "binomial_interval: need 0 <= successes <= trials, trials > 0 (got {} of {})",
        successes, trials));
  const double alpha = 1 - confidence;
  const auto k = static_cast<double>(successes), n = static_cast<double>(trials);
  Interval ci{k / n, 0, 1, confidence};
  if (successes > 0)
    ci.lower = boost::math::quantile(boost::math::beta_distribution<>(k, n - k + 1), alpha / 2);
  if (successes < trials)
    ci.upper =
        boost::math::quantile(boost::math::beta_distribution<>(k + 1, n - k), 1 - alpha / 2);
  return ci;
}

RateComparison compare_poisson_rates(std::int64_t count_a, double exposure_a,
                                     std::int64_t count_b, double exposure_b,
                                     double confidence) {
  check_confidence(confidence, "compare_poisson_rates");
  if (count_a < 0 || count_b < 0 || !(exposure_a > 0) || !(exposure_b > 0) ||
      !std::isfinite(exposure_a) || !std::isfinite(exposure_b))
    throw std::invalid_argument(fmt::format(
        "compare_poisson_rates: counts must be >= 0 and exposures positive (got {} / {}, {} / {})",
        count_a, exposure_a, count_b, exposure_b));
  RateComparison rc;
  rc.rate_a = static_cast<double>(count_a) / exposure_a;
  rc.rate_b = static_cast<double>(count_b) / exposure_b;
  const std::int64_t total = count_a + count_b;
  rc.ratio.confidence = confidence;
  if (total == 0) {
    rc.p_value = 1;
    rc.ratio = {nan_v, 0, inf_v, confidence};
  } else {
    const double pi0 = exposure_a / (exposure_a + exposure_b);
    const boost::math::binomial_distribution<> null(static_cast<double>(total), pi0);
    const auto ka = static_cast<double>(count_a);
    const double lower_tail = boost::math::cdf(null, ka);
    const double upper_tail =
        count_a == 0 ? 1.0 : boost::math::cdf(boost::math::complement(null, ka - 1));
    rc.p_value = std::min(1.0, 2 * std::min(lower_tail, upper_tail));
    // pi = ratio t_a / (ratio t_a + t_b) maps monotonically to ratio = pi / (1 - pi) t_b / t_a.
    const Interval pi = binomial_interval(count_a, total, confidence);
    auto to_ratio = [&](double p) {
      return p >= 1 ? inf_v : p / (1 - p) * exposure_b / exposure_a;
    };
    rc.ratio = {count_b == 0 ? inf_v : rc.rate_a / rc.rate_b, to_ratio(pi.lower),
                to_ratio(pi.upper), confidence};
  }
  rc.summary = fmt::format("rates {:.4g} ({} / {:.4g}) and {:.4g} ({} / {:.4g}): ratio {:.3g} "
                           "[{:.3g}, {:.3g}], p = {:.3g}: {}",
                           rc.rate_a, count_a, exposure_a, rc.rate_b, count_b, exposure_b,
                           rc.ratio.estimate, rc.ratio.lower, rc.ratio.upper, rc.p_value,
                           verdict(rc.p_value));
  return rc;
}

FieldComparison compare_fields(std::span<const double> a, std::span<const double> b, int nx,
                               int ny) {
  if (nx <= 0 || ny <= 0 || a.size() != static_cast<std::size_t>(nx) * ny ||
      b.size() != a.size())
    throw std::invalid_argument(fmt::format(
        "compare_fields: grids of {} and {} cells for shape {} x {}", a.size(), b.size(), nx,
        ny));
  FieldComparison fc;
  double ss = 0;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const std::size_t idx = static_cast<std::size_t>(iy) * nx + ix;
      if (!std::isfinite(a[idx]) || !std::isfinite(b[idx])) {
        ++fc.skipped;
        continue;
      }
      const double diff = std::abs(a[idx] - b[idx]);
      ss += diff * diff;
      ++fc.cells;
      if (fc.max_ix < 0 || diff > fc.max_abs) {
        fc.max_abs = diff;
        fc.max_ix = ix;
        fc.max_iy = iy;
      }
    }
  fc.rms = fc.cells > 0 ? std::sqrt(ss / fc.cells) : nan_v;
  if (fc.cells == 0) fc.max_abs = nan_v;
  fc.summary = fmt::format("fields {} x {}: RMS difference {:.4g}, max {:.4g} at cell ({}, {}), "
                           "{} cells compared, {} skipped (NaN)",
                           nx, ny, fc.rms, fc.max_abs, fc.max_ix, fc.max_iy, fc.cells,
                           fc.skipped);
  return fc;
}

}  // namespace hopper
