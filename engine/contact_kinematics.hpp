// The kinematics of one contact, shared by the grain-grain and grain-wall passes: from
// the unit normal (from the other body to grain a) and the relative motion to the
// contact law's inputs (contact_law.hpp), and from its force back to x, y. A wall is a
// body of infinite mass and radius at rest (spin_b = 0). The sums keep the order
// (relative sliding, then each spin) so both passes round exactly as before.
#pragma once
#include "core/contact_law.hpp"

namespace hopper {

// t = (n_y, -n_x); v_t = (v_a - v_b) . t + omega_a r_a + omega_b r_b (physics.md §3).
template <bool Friction>
inline ContactInput contact_input(double delta_n, double nx, double ny, double dvx, double dvy, double spin_a,
                                  double spin_b, double r_eff, double m_eff) {
  ContactInput c;
  c.delta_n = delta_n;
  c.v_n = -(dvx * nx + dvy * ny);
  c.v_t = Friction ? dvx * ny - dvy * nx + spin_a + spin_b : 0.0;
  c.r_eff = r_eff;
  c.m_eff = m_eff;
  return c;
}

// The force on grain a in x, y from its normal and tangential parts.
inline void force_xy(double f_n, double f_t, double nx, double ny, double& fx, double& fy) {
  fx = f_n * nx + f_t * ny;
  fy = f_n * ny - f_t * nx;
}

}  // namespace hopper
