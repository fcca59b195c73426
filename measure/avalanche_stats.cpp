#include "measure/avalanche_stats.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "measure/stats.hpp"

namespace hopper {

namespace {

void check_confidence(double confidence) {
  if (!(confidence > 0 && confidence < 1))
    throw std::invalid_argument(
        fmt::format("avalanche statistics: confidence must be in (0, 1), got {}", confidence));
}

// Student-t interval of the mean of x (n >= 2).
ConfidenceInterval student_t_mean(std::span<const double> x, double confidence, double& sd) {
  const auto n = static_cast<double>(x.size());
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  sd = std::sqrt(ss / (n - 1));
  const double t = boost::math::quantile(
      boost::math::complement(boost::math::students_t(n - 1), (1 - confidence) / 2));
  const double half = t * sd / std::sqrt(n);
  return {mean, mean - half, mean + half, confidence};
}

// Garwood's exact interval for a Poisson count k (measure/stats: the one rule).
ConfidenceInterval garwood(std::int64_t k, double confidence) {
  const PoissonBounds g = garwood_bounds(k, confidence);
  return {static_cast<double>(k), g.lower, g.upper, confidence};
}

ConfidenceInterval scaled(ConfidenceInterval ci, double factor) {
  ci.estimate *= factor;
  ci.lower *= factor;
  ci.upper *= factor;
  return ci;
}

void check_mean_size_points(std::span<const MeanSizePoint> points, const char* what) {
  if (points.size() < 3)
    throw std::invalid_argument(
        fmt::format("{}: needs at least 3 points, got {}", what, points.size()));
  for (const auto& p : points) {
    if (!std::isfinite(p.r) || !std::isfinite(p.mean_size) || !std::isfinite(p.error))
      throw std::invalid_argument(fmt::format("{}: non-finite point at R = {}", what, p.r));
    if (!(p.mean_size > 0) || !(p.error > 0))
      throw std::invalid_argument(fmt::format(
          "{}: mean size and its error must be positive at R = {} (got {} +- {})", what, p.r,
          p.mean_size, p.error));
  }
}

// Weighted linear least squares y = X beta with y_i's errors sigma_i: beta, its
// covariance (X^T W X)^{-1} and chi^2.
struct LinearFit {
  Eigen::VectorXd beta;
  Eigen::MatrixXd cov;
  double chi2 = 0;
};

LinearFit fit_linear(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                     const Eigen::VectorXd& sigma) {
  const Eigen::VectorXd w = sigma.cwiseInverse();
  const Eigen::MatrixXd xw = w.asDiagonal() * x;
  const Eigen::VectorXd yw = w.asDiagonal() * y;
  LinearFit f;
  // QR on the weighted design: stabler than forming the normal equations.
  f.beta = xw.colPivHouseholderQr().solve(yw);
  f.cov = (xw.transpose() * xw).inverse();
  f.chi2 = (yw - xw * f.beta).squaredNorm();
  return f;
}

// ln<s> and its first-order error error/<s>.
void log_data(std::span<const MeanSizePoint> points, Eigen::VectorXd& ln_s,
              Eigen::VectorXd& sigma_ln) {
  const auto n = static_cast<Eigen::Index>(points.size());
  ln_s.resize(n);
  sigma_ln.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    ln_s[i] = std::log(points[i].mean_size);
    sigma_ln[i] = points[i].error / points[i].mean_size;
  }
}

// For fixed R_c, ln<s> = ln A - gamma ln(R_c - R) is linear in (ln A, gamma).
LinearFit power_law_at(std::span<const MeanSizePoint> points, const Eigen::VectorXd& ln_s,
                       const Eigen::VectorXd& sigma_ln, double r_c) {
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd x(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i, 0) = 1;
    x(i, 1) = -std::log(r_c - points[i].r);
  }
  return fit_linear(x, ln_s, sigma_ln);
}

}  // namespace

std::vector<SurvivalPoint> compute_survival(std::span<const std::int64_t> sizes) {
  std::vector<std::int64_t> sorted(sizes.begin(), sizes.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<SurvivalPoint> out;
  const double n = static_cast<double>(sorted.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (i > 0 && sorted[i] == sorted[i - 1]) continue;
    // sorted[i] is the first of its value: sizes >= it are the n - i from here on.
    out.push_back({sorted[i], static_cast<double>(sorted.size() - i) / n});
  }
  return out;
}

ExponentialTail fit_exponential_tail(std::span<const std::int64_t> sizes,
                                     std::int64_t tail_start) {
  double excess_sum = 0;
  int m = 0;
  for (std::int64_t s : sizes)
    if (s >= tail_start) {
      excess_sum += static_cast<double>(s - tail_start);
      ++m;
    }
  if (m < 2)
    throw std::invalid_argument(fmt::format(
        "fit_exponential_tail: needs at least 2 sizes >= {}, got {}", tail_start, m));
  if (excess_sum == 0)
    throw std::invalid_argument(fmt::format(
        "fit_exponential_tail: every size in the tail equals s0 = {}: no tail", tail_start));
  const double mean_excess = excess_sum / m;
  ExponentialTail t;
  t.tail_start = tail_start;
  t.tail_count = m;
  t.scale = 1 / std::log1p(1 / mean_excess);
  t.scale_err = t.scale * t.scale / std::sqrt(m * mean_excess * (mean_excess + 1));
  return t;
}

AvalancheSummary summarize_avalanches(std::span<const std::int64_t> sizes,
                                      std::span<const double> durations_s, double confidence,
                                      std::int64_t min_size) {
  check_confidence(confidence);
  if (min_size < 0)
    throw std::invalid_argument(
        fmt::format("summarize_avalanches: min_size must be >= 0, got {}", min_size));
  if (sizes.size() < 2)
    throw std::invalid_argument(fmt::format(
        "summarize_avalanches: needs at least 2 avalanches, got {}", sizes.size()));
  std::int64_t total = 0;
  for (std::int64_t s : sizes) {
    if (s < min_size)
      throw std::invalid_argument(fmt::format(
          "summarize_avalanches: avalanche sizes must be >= {}, got {}", min_size, s));
    total += s;
  }
  if (total == 0)
    throw std::invalid_argument("summarize_avalanches: every avalanche has size 0");
  if (!durations_s.empty() && durations_s.size() != sizes.size())
    throw std::invalid_argument(fmt::format(
        "summarize_avalanches: {} durations for {} avalanches", durations_s.size(),
        sizes.size()));

  AvalancheSummary out;
  out.count = static_cast<int>(sizes.size());
  std::vector<double> x(sizes.begin(), sizes.end());
  out.mean_ci = student_t_mean(x, confidence, out.size_sd);
  out.mean_size = out.mean_ci.estimate;
  out.mean_ci_half_width = out.mean_ci.upper - out.mean_size;
  // The true mean is >= min_size (every size is): cutting the interval there keeps every
  // true mean it held, so the coverage is the t interval's (physics.md §6.6).
  if (out.mean_ci.lower < static_cast<double>(min_size)) {
    out.mean_ci.lower = static_cast<double>(min_size);
    out.mean_ci_clamped = true;
  }

  const double n = out.count;
  const double alpha = 1 - confidence;
  const boost::math::chi_squared chi2_2n(2 * n);
  out.mean_ci_exponential = {
      out.mean_size,
      2 * n * out.mean_size / boost::math::quantile(chi2_2n, 1 - alpha / 2),
      2 * n * out.mean_size / boost::math::quantile(chi2_2n, alpha / 2), confidence};

  out.survival = compute_survival(sizes);
  out.clog_probability_per_grain =
      scaled(garwood(out.count, confidence), 1 / static_cast<double>(total));

  if (!durations_s.empty()) {
    double total_s = 0;
    for (double t : durations_s) {
      if (!(t > 0) || !std::isfinite(t))
        throw std::invalid_argument(
            fmt::format("summarize_avalanches: durations must be positive, got {} s", t));
      total_s += t;
    }
    double sd = 0;
    out.mean_duration_s = student_t_mean(durations_s, confidence, sd);
    out.clog_rate_per_s = scaled(garwood(out.count, confidence), 1 / total_s);
  }
  return out;
}

ExponentialGrowthFit fit_exponential_growth(std::span<const MeanSizePoint> points) {
  check_mean_size_points(points, "fit_exponential_growth");
  Eigen::VectorXd ln_s, sigma_ln;
  log_data(points, ln_s, sigma_ln);
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd x(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i, 0) = 1;
    x(i, 1) = points[i].r * points[i].r;
  }
  const LinearFit f = fit_linear(x, ln_s, sigma_ln);
  ExponentialGrowthFit out;
  out.b = std::exp(f.beta[0]);
  out.b_err = out.b * std::sqrt(f.cov(0, 0));
  out.a = f.beta[1];
  out.a_err = std::sqrt(f.cov(1, 1));
  out.chi2 = f.chi2;
  out.ndf = static_cast<int>(n) - 2;
  out.p_value = chi2_survival(out.chi2, out.ndf);
  return out;
}

PowerLawDivergenceFit fit_power_law_divergence(std::span<const MeanSizePoint> points) {
  check_mean_size_points(points, "fit_power_law_divergence");
  Eigen::VectorXd ln_s, sigma_ln;
  log_data(points, ln_s, sigma_ln);
  double r_min = points[0].r, r_max = points[0].r;
  for (const auto& p : points) {
    r_min = std::min(r_min, p.r);
    r_max = std::max(r_max, p.r);
  }
  const double span = r_max > r_min ? r_max - r_min : std::max(std::abs(r_max), 1.0);
  // chi^2 profiled over (ln A, gamma), as a function of u = log10((R_c - R_max) / span).
  auto profile = [&](double u) {
    return power_law_at(points, ln_s, sigma_ln, r_max + span * std::pow(10.0, u)).chi2;
  };
  constexpr double u_lo = -6, u_hi = 4;
  constexpr int grid = 201;
  int best = 0;
  double best_chi2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < grid; ++i) {
    const double c = profile(u_lo + (u_hi - u_lo) * i / (grid - 1));
    if (c < best_chi2) {
      best_chi2 = c;
      best = i;
    }
  }
  const double du = (u_hi - u_lo) / (grid - 1);
  double lo = u_lo + du * std::max(best - 1, 0), hi = u_lo + du * std::min(best + 1, grid - 1);
  // Golden section on the bracket around the grid minimum.
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = profile(x1), f2 = profile(x2);
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = profile(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = profile(x2);
    }
  }
  const double u = (lo + hi) / 2;
  const double r_c = r_max + span * std::pow(10.0, u);
  const LinearFit f = power_law_at(points, ln_s, sigma_ln, r_c);
  const double ln_a = f.beta[0], gamma = f.beta[1];

  // Full covariance of (ln A, R_c, gamma) from the Jacobian of the log model.
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd jac(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double gap = r_c - points[i].r;
    jac(i, 0) = 1 / sigma_ln[i];
    jac(i, 1) = -gamma / gap / sigma_ln[i];
    jac(i, 2) = -std::log(gap) / sigma_ln[i];
  }
  const Eigen::Matrix3d jtj = jac.transpose() * jac;
  const Eigen::Vector3d s = jtj.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::Matrix3d cov = s.asDiagonal() *
                              (s.asDiagonal() * jtj * s.asDiagonal()).inverse() *
                              s.asDiagonal();

  PowerLawDivergenceFit out;
  out.a = std::exp(ln_a);
  out.a_err = out.a * std::sqrt(cov(0, 0));
  out.r_c = r_c;
  out.r_c_err = std::sqrt(cov(1, 1));
  out.gamma = gamma;
  out.gamma_err = std::sqrt(cov(2, 2));
  out.chi2 = f.chi2;
  out.ndf = static_cast<int>(n) - 3;
  out.p_value = chi2_survival(out.chi2, out.ndf);
  out.r_c_at_bound = best == 0 || best == grid - 1;
  return out;
}

MeanSizeLawFits fit_mean_size_laws(std::span<const MeanSizePoint> points) {
  MeanSizeLawFits out;
  out.power_law = fit_power_law_divergence(points);
  out.exponential = fit_exponential_growth(points);
  const auto& pl = out.power_law;
  const auto& ex = out.exponential;
  std::string verdict;
  const double p_pl = std::isnan(pl.p_value) ? -1 : pl.p_value;
  if (p_pl < 0.01 && ex.p_value < 0.01)
    verdict = "neither law fits (both p < 0.01)";
  else if (p_pl >= 0.05 && ex.p_value >= 0.05)
    verdict = "both laws are acceptable (p >= 0.05): the data cannot tell them apart";
  else if (p_pl > ex.p_value)
    verdict = "the power-law divergence fits better";
  else
    verdict = "the exponential growth fits better";
  out.summary = fmt::format(
      "<s> = A (R_c - R)^-gamma: R_c = {:.4g} +- {:.2g}, gamma = {:.4g} +- {:.2g}, "
      "chi2/ndf = {:.3g}/{} (p = {:.3g}){}; <s> = B exp(a R^2): a = {:.4g} +- {:.2g}, "
      "chi2/ndf = {:.3g}/{} (p = {:.3g}); {}",
      pl.r_c, pl.r_c_err, pl.gamma, pl.gamma_err, pl.chi2, pl.ndf, pl.p_value,
      pl.r_c_at_bound ? ", R_c at the scan's edge" : "", ex.a, ex.a_err, ex.chi2, ex.ndf,
      ex.p_value, verdict);
  return out;
}

}  // namespace hopper
