#include "measure/beverloo_profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace hopper {
namespace {

struct Points {
  std::vector<double> d, q, w;  // D, Q, 1 / sigma^2
};

// chi2_p(k) and C*(k); +inf outside the domain D - k d > 0.
double chi2_at(const Points& p, double sqrt_g, double dg, double k, double* c = nullptr) {
  double sqq = 0, sqf = 0, sff = 0;
  for (std::size_t i = 0; i < p.d.size(); ++i) {
    const double x = p.d[i] - k * dg;
    if (!(x > 0)) return INFINITY;
    const double f = sqrt_g * x * std::sqrt(x);
    sqq += p.w[i] * p.q[i] * p.q[i], sqf += p.w[i] * p.q[i] * f, sff += p.w[i] * f * f;
  }
  if (c) *c = sqf / sff;
  return std::max(0.0, sqq - sqf * sqf / sff);
}

// Golden-section minimum of chi2_p on [lo, hi] (unimodal near the minimum: a scan first).
double minimise(const Points& p, double sqrt_g, double dg, double lo, double hi) {
  const double r = (std::sqrt(5.0) - 1) / 2;
  double a = lo, b = hi, x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = chi2_at(p, sqrt_g, dg, x1), f2 = chi2_at(p, sqrt_g, dg, x2);
  for (int it = 0; it < 200 && b - a > 1e-12 * (1 + std::abs(a)); ++it) {
    if (f1 < f2) b = x2, x2 = x1, f2 = f1, x1 = b - r * (b - a), f1 = chi2_at(p, sqrt_g, dg, x1);
    else a = x1, x1 = x2, f1 = f2, x2 = a + r * (b - a), f2 = chi2_at(p, sqrt_g, dg, x2);
  }
  return (a + b) / 2;
}

// Where chi2_p crosses `level` between `inside` (below it) and `outside` (above it).
double crossing(const Points& p, double sqrt_g, double dg, double inside, double outside, double level) {
  for (int it = 0; it < 200 && std::abs(outside - inside) > 1e-12 * (1 + std::abs(inside)); ++it) {
    const double mid = (inside + outside) / 2;
    (chi2_at(p, sqrt_g, dg, mid) <= level ? inside : outside) = mid;
  }
  return (inside + outside) / 2;
}

}  // namespace

BeverlooProfile profile_k(std::span<const BeverlooPoint> points, double g_eff_m_s2, double grain_d_m,
                          double delta_chi2) {
  if (!(g_eff_m_s2 > 0) || !(grain_d_m > 0)) throw std::invalid_argument("profile_k: g* and d must be positive");
  Points p;
  for (const auto& pt : points) {
    if (!pt.included) continue;
    if (!(pt.q > 0) || !(pt.q_err > 0) || !std::isfinite(pt.outlet_m))
      throw std::invalid_argument(fmt::format("profile_k: bad point at D = {} m", pt.outlet_m));
    p.d.push_back(pt.outlet_m), p.q.push_back(pt.q), p.w.push_back(1 / (pt.q_err * pt.q_err));
  }
  if (p.d.size() < 3) throw std::invalid_argument("profile_k: needs at least 3 included points");
  const double sqrt_g = std::sqrt(g_eff_m_s2), dg = grain_d_m;
  const double k_edge = *std::min_element(p.d.begin(), p.d.end()) / dg;  // D_min - k d = 0
  // Scan k on a grid below the edge (the profile may have a shallow second dip near the
  // edge; the grid finds the global minimum, golden section refines it).
  constexpr int n = 400;
  const double span = std::max(10.0, 2 * std::abs(k_edge));
  const double lo_scan = k_edge - span;
  double best = INFINITY, best_k = lo_scan;
  const double step = span / n;
  for (int i = 0; i < n; ++i) {
    const double k = lo_scan + step * i;
    const double v = chi2_at(p, sqrt_g, dg, k);
    if (v < best) best = v, best_k = k;
  }
  const double hi_bracket = std::min(best_k + step, k_edge * (1 - 1e-15) - 1e-15);
  BeverlooProfile out;
  out.delta_chi2 = delta_chi2;
  out.k = minimise(p, sqrt_g, dg, best_k - step, hi_bracket);
  out.chi2 = chi2_at(p, sqrt_g, dg, out.k, &out.c);
  out.ndf = int(p.d.size()) - 2;
  const double level = out.chi2 + delta_chi2;
  // Upward: to the domain edge; a profile still below the level there is open.
  const double near_edge = k_edge - 1e-9 * std::max(1.0, std::abs(k_edge));
  out.k_hi = chi2_at(p, sqrt_g, dg, near_edge) <= level ? NAN : crossing(p, sqrt_g, dg, out.k, near_edge, level);
  // Downward: steps doubling until above the level, at most 1000 below k_hat.
  double d = std::max(step, 1e-3), outside = out.k - d;
  while (chi2_at(p, sqrt_g, dg, outside) <= level && d < 1000) d *= 2, outside = out.k - d;
  out.k_lo = chi2_at(p, sqrt_g, dg, outside) <= level ? NAN : crossing(p, sqrt_g, dg, out.k, outside, level);
  return out;
}

}  // namespace hopper
