#include "measure/beverloo_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "measure/stats.hpp"

namespace hopper {

namespace {

struct IncludedPoints {
  std::vector<double> d_m, q, q_err;
  std::vector<BeverlooPoint> excluded;
};

IncludedPoints select_points(std::span<const BeverlooPoint> points, double g_eff_m_s2,
                             double grain_d_m, int min_points, const char* what) {
  if (!(g_eff_m_s2 > 0) || !std::isfinite(g_eff_m_s2))
    throw std::invalid_argument(fmt::format("{}: g* must be positive, got {}", what, g_eff_m_s2));
  if (!(grain_d_m > 0) || !std::isfinite(grain_d_m))
    throw std::invalid_argument(
        fmt::format("{}: grain diameter must be positive, got {} m", what, grain_d_m));
  IncludedPoints p;
  for (const auto& pt : points) {
    if (!pt.included) {
      p.excluded.push_back(pt);
      continue;
    }
    if (!std::isfinite(pt.outlet_m) || !std::isfinite(pt.q) || !std::isfinite(pt.q_err))
      throw std::invalid_argument(
          fmt::format("{}: non-finite point at D = {} m (Q = {}, error {})", what, pt.outlet_m,
                      pt.q, pt.q_err));
    if (!(pt.q > 0))
      throw std::invalid_argument(fmt::format(
          "{}: flow rate must be positive at D = {} m, got {} (exclude the run instead)", what,
          pt.outlet_m, pt.q));
    if (!(pt.q_err > 0))
      throw std::invalid_argument(fmt::format(
          "{}: flow-rate error must be positive at D = {} m, got {}", what, pt.outlet_m,
          pt.q_err));
    p.d_m.push_back(pt.outlet_m);
    p.q.push_back(pt.q);
    p.q_err.push_back(pt.q_err);
  }
  if (static_cast<int>(p.d_m.size()) < min_points)
    throw std::invalid_argument(fmt::format("{}: needs at least {} included points, got {}",
                                            what, min_points, p.d_m.size()));
  return p;
}

// chi^2 and the Jacobian (rows weighted by 1/sigma) of Q = A (D - k d)^n at theta.
// Returns false when some D - k d <= 0 (outside the model's domain).
bool evaluate_power_law(const IncludedPoints& p, double grain_d_m, const Eigen::Vector3d& theta,
                        double& chi2, Eigen::MatrixXd* jac, Eigen::VectorXd* resid) {
  const double a = theta[0], k = theta[1], n = theta[2];
  const auto count = static_cast<Eigen::Index>(p.d_m.size());
  chi2 = 0;
  for (Eigen::Index i = 0; i < count; ++i) {
    const double x = p.d_m[i] - k * grain_d_m;
    if (!(x > 0)) return false;
    const double xn = std::pow(x, n);
    const double model = a * xn;
    const double r = (p.q[i] - model) / p.q_err[i];
    chi2 += r * r;
    if (jac) {
      (*jac)(i, 0) = xn / p.q_err[i];
      (*jac)(i, 1) = -a * n * std::pow(x, n - 1) * grain_d_m / p.q_err[i];
      (*jac)(i, 2) = model * std::log(x) / p.q_err[i];
      (*resid)[i] = r;
    }
  }
  return std::isfinite(chi2);
}

// (J^T J)^{-1} computed on columns scaled to unit diagonal, which keeps the strongly
// correlated A-n pair well conditioned.
Eigen::Matrix3d covariance_from(const Eigen::Matrix3d& jtj) {
  const Eigen::Vector3d s = jtj.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::Matrix3d scaled = s.asDiagonal() * jtj * s.asDiagonal();
  const Eigen::Matrix3d inv = scaled.ldlt().solve(Eigen::Matrix3d::Identity());
  return s.asDiagonal() * inv * s.asDiagonal();
}

BeverlooFreeExponentFit fit_free_exponent(const IncludedPoints& p, double grain_d_m,
                                          double a0, double k0) {
  const auto count = static_cast<Eigen::Index>(p.d_m.size());
  const double d_min = *std::min_element(p.d_m.begin(), p.d_m.end());
  // The seed must lie in the domain D - k d > 0 for every point.
  if (!(k0 * grain_d_m < d_min)) k0 = 0.5 * d_min / grain_d_m;
  Eigen::Vector3d theta(a0, k0, 1.5);

  Eigen::MatrixXd jac(count, 3);
  Eigen::VectorXd resid(count);
  double chi2 = 0;
  BeverlooFreeExponentFit fit;
  if (!evaluate_power_law(p, grain_d_m, theta, chi2, &jac, &resid)) return fit;

  double lambda = 1e-3;
  constexpr int max_iterations = 500;
  int it = 0;
  for (; it < max_iterations; ++it) {
    const Eigen::Matrix3d jtj = jac.transpose() * jac;
    const Eigen::Vector3d jtr = jac.transpose() * resid;
    bool accepted = false;
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    while (lambda < 1e12) {
      Eigen::Matrix3d lhs = jtj;
      lhs.diagonal() *= (1 + lambda);  // Marquardt's scaling: invariant to parameter units
      step = lhs.ldlt().solve(jtr);
      double trial_chi2 = 0;
      const Eigen::Vector3d trial = theta + step;
      if (evaluate_power_law(p, grain_d_m, trial, trial_chi2, nullptr, nullptr) &&
          trial_chi2 <= chi2) {
        theta = trial;
        const double old = chi2;
        evaluate_power_law(p, grain_d_m, theta, chi2, &jac, &resid);
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
        // Converged when the step is far below the parameters' own errors.
        const Eigen::Matrix3d cov = covariance_from(jtj);
        bool small = true;
        for (int j = 0; j < 3; ++j)
          if (std::abs(step[j]) > 1e-9 * std::sqrt(cov(j, j))) small = false;
        if (small || old - chi2 <= 1e-14 * (1 + chi2)) {
          fit.converged = true;
        }
        break;
      }
      lambda *= 10;
    }
    if (!accepted) {
      // No downhill step at any damping: we are at the minimum to rounding.
      fit.converged = true;
      break;
    }
    if (fit.converged) break;
  }
  const Eigen::Matrix3d cov = covariance_from(jac.transpose() * jac);
  fit.a = theta[0];
  fit.k = theta[1];
  fit.n = theta[2];
  fit.a_err = std::sqrt(cov(0, 0));
  fit.k_err = std::sqrt(cov(1, 1));
  fit.n_err = std::sqrt(cov(2, 2));
  fit.chi2 = chi2;
  fit.ndf = static_cast<int>(count) - 3;
  fit.p_value = chi2_survival(chi2, fit.ndf);
  fit.iterations = it + 1;
  return fit;
}

BeverlooFit fit_linearised(IncludedPoints p, double g_eff_m_s2, double grain_d_m) {
  const auto count = static_cast<Eigen::Index>(p.d_m.size());
  // Normal equations of y = a + b D, weights w = 1 / sigma_y^2.
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  std::vector<double> y(count), sigma_y(count);
  for (Eigen::Index i = 0; i < count; ++i) {
    y[i] = std::cbrt(p.q[i] * p.q[i]);
    sigma_y[i] = (2.0 / 3.0) * p.q_err[i] / std::cbrt(p.q[i]);
    const double w = 1 / (sigma_y[i] * sigma_y[i]);
    const Eigen::Vector2d x(1, p.d_m[i]);
    normal += w * x * x.transpose();
    rhs += w * y[i] * x;
  }
  const Eigen::Matrix2d cov = normal.inverse();  // 2x2: the closed form is exact enough
  const Eigen::Vector2d beta = cov * rhs;
  const double a = beta[0], b = beta[1];
  if (!(b > 0))
    throw std::invalid_argument(fmt::format(
        "fit_beverloo: Q^(2/3) does not increase with D (slope {}): no Beverloo law", b));

  BeverlooFit fit;
  fit.intercept = a;
  fit.slope = b;
  fit.var_intercept = cov(0, 0);
  fit.var_slope = cov(1, 1);
  fit.cov_intercept_slope = cov(0, 1);
  for (Eigen::Index i = 0; i < count; ++i) {
    const double r = (y[i] - a - b * p.d_m[i]) / sigma_y[i];
    fit.chi2 += r * r;
  }
  fit.points_used = static_cast<int>(count);
  fit.ndf = fit.points_used - 2;
  fit.p_value = chi2_survival(fit.chi2, fit.ndf);

  // (a, b) -> (C, k): C = b^{3/2} / sqrt(g*), k = -a / (b d).
  fit.c = std::pow(b, 1.5) / std::sqrt(g_eff_m_s2);
  fit.k = -a / (b * grain_d_m);
  Eigen::Matrix2d jac;
  jac << 0, 1.5 * std::sqrt(b) / std::sqrt(g_eff_m_s2),  // dC/da, dC/db
      -1 / (b * grain_d_m), a / (b * b * grain_d_m);     // dk/da, dk/db
  const Eigen::Matrix2d cov_ck = jac * cov * jac.transpose();
  fit.c_err = std::sqrt(cov_ck(0, 0));
  fit.k_err = std::sqrt(cov_ck(1, 1));
  fit.cov_c_k = cov_ck(0, 1);
  fit.excluded = std::move(p.excluded);
  return fit;
}

}  // namespace

double mass_mean_diameter(double x_b, double d_small_m, double d_big_m) {
  if (!(x_b >= 0 && x_b <= 1))
    throw std::invalid_argument(
        fmt::format("mass_mean_diameter: X_B must be in [0, 1], got {}", x_b));
  return x_b * d_big_m + (1 - x_b) * d_small_m;
}

BeverlooFit fit_beverloo(std::span<const BeverlooPoint> points, double g_eff_m_s2,
                         double grain_d_m) {
  IncludedPoints p = select_points(points, g_eff_m_s2, grain_d_m, 3, "fit_beverloo");
  const bool free_exponent_possible = p.d_m.size() >= 4;
  IncludedPoints copy_for_free;
  if (free_exponent_possible) copy_for_free = p;
  BeverlooFit fit = fit_linearised(std::move(p), g_eff_m_s2, grain_d_m);
  if (free_exponent_possible) {
    BeverlooFreeExponentFit free =
        fit_free_exponent(copy_for_free, grain_d_m, std::pow(fit.slope, 1.5), fit.k);
    if (free.converged) fit.free_exponent = free;
  }
  return fit;
}

BeverlooFreeExponentFit fit_beverloo_free_exponent(std::span<const BeverlooPoint> points,
                                                   double g_eff_m_s2, double grain_d_m) {
  IncludedPoints p =
      select_points(points, g_eff_m_s2, grain_d_m, 4, "fit_beverloo_free_exponent");
  IncludedPoints copy = p;
  const BeverlooFit seed = fit_linearised(std::move(copy), g_eff_m_s2, grain_d_m);
  return fit_free_exponent(p, grain_d_m, std::pow(seed.slope, 1.5), seed.k);
}

double beverloo_c_dimensionless(double c, double q_unit_area_rate_m2_s) {
  return c * q_unit_area_rate_m2_s;
}

}  // namespace hopper
