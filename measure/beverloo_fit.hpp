// Beverloo's law in 2D (physics.md §6.7): Q = C sqrt(g*) (D - k d)^{3/2}, fitted over a sweep of
// the outlet width D.
//
// Units: D and d in metres, g* in m/s^2. Q in whatever unit the caller uses (the project
// reports m_S per second); C then has units of "Q unit / (sqrt(m/s^2) m^{3/2})". To make C
// dimensionless, pass the result to `beverloo_c_dimensionless` with the area flow rate
// (m^2/s) that one unit of Q stands for (see there).
//
// Method (the linear fit): y = Q^{2/3} is linear in D, y = a + b D with
// b = (C sqrt(g*))^{2/3} and a = -b k d, so C = b^{3/2} / sqrt(g*) and k = -a / (b d).
// Weighted least squares with sigma_y = (2/3) Q^{-1/3} sigma_Q (first-order error
// propagation); C and k take their errors from the full (a, b) covariance matrix through
// the Jacobian of (a, b) -> (C, k), so the strong a-b anticorrelation is kept. The errors
// assume the stated sigma_Q are right (they are not rescaled by chi^2/ndf): the chi^2
// p-value says whether they are.
//
// The exponent-free check Q = A (D - k d)^n is a weighted nonlinear least-squares fit in Q
// (Levenberg-Marquardt, seeded from the linear fit with n = 3/2); n and its error test the
// 3/2 law. It needs at least 4 included points (3 parameters, 1 degree of freedom).
#pragma once
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hopper {

struct BeverlooPoint {
  double outlet_m = 0;  // D
  double q = 0;         // flow rate, any unit (> 0 for included points)
  double q_err = 0;     // 1-sigma error of q, same unit (> 0 for included points)
  bool included = true;
  std::string reason;   // why it is excluded (clogged, unsteady, ...), empty if included
};

// Q = A (D - k d)^n with free n (A in "Q unit / m^n").
struct BeverlooFreeExponentFit {
  double a = 0, a_err = 0;
  double k = 0, k_err = 0;
  double n = 0, n_err = 0;
  double chi2 = 0;
  int ndf = 0;
  double p_value = 0;
  int iterations = 0;
  bool converged = false;
};

struct BeverlooFit {
  double c = 0, c_err = 0;    // Q unit / (sqrt(m/s^2) m^{3/2})
  double k = 0, k_err = 0;    // dimensionless
  double cov_c_k = 0;         // covariance of C and k
  // The linear fit itself: y = Q^{2/3} = intercept + slope * D (units Q^{2/3}, Q^{2/3}/m).
  double intercept = 0, slope = 0;
  double var_intercept = 0, var_slope = 0, cov_intercept_slope = 0;
  double chi2 = 0;            // sum ((y_i - a - b D_i) / sigma_y,i)^2
  int ndf = 0;                // included points - 2
  double p_value = 0;         // P(chi^2_ndf >= chi2)
  int points_used = 0;
  std::vector<BeverlooPoint> excluded;  // kept with their reasons, for the report
  std::optional<BeverlooFreeExponentFit> free_exponent;  // when >= 4 points and it converged
};

// d_m = X_B d_B + (1 - X_B) d_S (physics.md §6.7): the mass-mean diameter of a bidisperse mixture,
// X_B the mass fraction of big grains. Metres in, metres out.
double mass_mean_diameter(double x_b, double d_small_m, double d_big_m);

// Throws std::invalid_argument with fewer than 3 included points, or an included point
// with Q <= 0, sigma_Q <= 0, or non-finite values; or g* <= 0, d <= 0.
BeverlooFit fit_beverloo(std::span<const BeverlooPoint> points, double g_eff_m_s2,
                         double grain_d_m);

// The exponent-free fit alone; throws std::invalid_argument with fewer than 4 included
// points (and for the reasons above). Returns converged = false if Levenberg-Marquardt
// did not converge (its parameters are then the last iterate).
BeverlooFreeExponentFit fit_beverloo_free_exponent(std::span<const BeverlooPoint> points,
                                                   double g_eff_m_s2, double grain_d_m);

// Dimensionless C: C_dimless = C * q_unit_area_rate_m2_s, where q_unit_area_rate_m2_s is
// the bulk area flow (m^2/s) that one unit of Q stands for. In 2D the mass flow is
// W = C rho_b sqrt(g*) (D - k d)^{3/2} with rho_b = phi m_S / A_S the bulk mass per area,
// so for Q in m_S per second: q_unit_area_rate_m2_s = A_S / phi (A_S = pi d_S^2 / 4, the
// small-grain area, phi the packing fraction of the flowing bulk).
double beverloo_c_dimensionless(double c, double q_unit_area_rate_m2_s);

}  // namespace hopper
