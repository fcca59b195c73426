// k's confidence interval from the profile likelihood of Beverloo's law (issue 20). k and
// C are strongly correlated (a larger k lowers every D - k d, which a larger C makes up),
// so the symmetric error sqrt(var k) of the linearised fit, which assumes a parabolic
// chi^2 in (a, b) and propagates it to first order, can misstate the interval. Here k is
// scanned and C minimised for each k, in Q itself with the stated sigma_Q (the Gaussian
// likelihood, no linearisation):
//
//   chi2_p(k) = min_C sum ((Q_i - C f_i(k)) / sigma_i)^2,  f_i(k) = sqrt(g*) (D_i - k d)^{3/2}
//             = S_QQ - S_Qf^2 / S_ff   (C linear: C*(k) = S_Qf / S_ff, S_xy = sum x_i y_i / sigma_i^2)
//
// k_hat minimises chi2_p; the interval is where chi2_p - chi2_p(k_hat) <= delta (3.84:
// 95 % for one parameter, Wilks). The model needs D - k d > 0 at every point, so k lies
// below D_min / d; an interval reaching that edge (or k far below, |k - k_hat| > 1000) is
// open on that side (NaN bound), said so, not clipped silently.
#pragma once
#include <span>

#include "measure/beverloo_fit.hpp"

namespace hopper {

struct BeverlooProfile {
  double k = 0;              // the profile's minimum (the fit in Q, not in Q^{2/3})
  double c = 0;              // C*(k_hat)
  double chi2 = 0;           // chi2_p(k_hat)
  int ndf = 0;               // points - 2
  double k_lo = 0, k_hi = 0; // the interval; NaN where it is open (see above)
  double delta_chi2 = 3.84;
};

// Included points only (as fit_beverloo: throws std::invalid_argument with fewer than 3).
BeverlooProfile profile_k(std::span<const BeverlooPoint> points, double g_eff_m_s2, double grain_d_m,
                          double delta_chi2 = 3.84);

}  // namespace hopper
