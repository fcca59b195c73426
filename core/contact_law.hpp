// The contact law of physics.md §3 (paper Eq. 3-4): Hertz normal force with the
// sqrt(5/6)-beta viscous damping, and a Cundall-Strack tangential spring with history,
// the same damping form and a Coulomb cap. A pure function of the contact's kinematics:
// it knows nothing of neighbour lists, walls or where the history is kept.
#pragma once
#include <cmath>

namespace hopper {

// Material constants of one pair of species (grain-grain or grain-wall), computed once.
struct PairMaterial {
  double e_star;     // E*, Pa: 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double g_star;     // G*, Pa: 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j (Mindlin)
  double st_modulus; // 8 G* (mindlin) or 8 E* (paper), Pa: S_t = st_modulus sqrt(R* dn)
  double damp;       // -2 sqrt(5/6) beta >= 0, with beta = ln e / sqrt(ln^2 e + pi^2)
  double mu;         // Coulomb friction
  bool clamp_attractive;
};

double beta_of_restitution(double e);  // -> -1 as e -> 0, 0 at e = 1

// Kinematics of one contact, in the contact frame: n from j to i, t = (n_y, -n_x).
struct ContactInput {
  double delta_n;  // overlap, m (> 0 in contact)
  double v_n;      // rate at which the overlap grows, m/s
  double v_t;      // tangential velocity of i's contact point relative to j's, along t, m/s
  double r_eff;    // R*, m
  double m_eff;    // m*, kg
};

struct ContactForce {
  double f_n;  // normal force on i along n (repulsive > 0), N
  double f_t;  // tangential force on i along t, N
};

// Advances the tangential spring xi_t (m, in/out) by v_t dt and returns the forces.
// The spring is reset to the Coulomb cap on slip (Cundall-Strack).
inline ContactForce hertz_mindlin(const ContactInput& c, const PairMaterial& m, double dt, double& xi_t) {
  const double sqrt_rd = std::sqrt(c.r_eff * c.delta_n);  // sqrt(R* dn)
  const double s_n = 2.0 * m.e_star * sqrt_rd;             // S_n, N/m
  // (4/3) E* sqrt(R*) dn^{3/2} == (2/3) S_n dn : no pow() in the hot loop.
  double f_n = (2.0 / 3.0) * s_n * c.delta_n + m.damp * std::sqrt(s_n * c.m_eff) * c.v_n;
  if (m.clamp_attractive && f_n < 0.0) f_n = 0.0;

  xi_t += c.v_t * dt;
  const double s_t = m.st_modulus * sqrt_rd;
  const double damp_t = m.damp * std::sqrt(s_t * c.m_eff);
  double f_t = -s_t * xi_t - damp_t * c.v_t;  // damping opposes sliding (paper Eq. 4)
  const double cap = m.mu * (f_n > 0.0 ? f_n : 0.0);
  if (std::abs(f_t) > cap) {
    f_t = std::copysign(cap, f_t);
    xi_t = s_t > 0.0 ? -(f_t + damp_t * c.v_t) / s_t : 0.0;  // spring consistent with the cap
  }
  return {f_n, f_t};
}

}  // namespace hopper
