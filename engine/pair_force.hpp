// One grain-grain pair of the pair pass (physics.md §3): the scalar reference that the
// SIMD kernel (pair_kernel.hpp) must reproduce bit for bit, and the kernel's own tail.
// Every operation is an IEEE add, multiply, divide, square root, compare or sign
// operation, written in the order the SIMD lanes evaluate it; the project builds with
// -ffp-contract=off (CMakeLists.txt), so no multiply-add is fused on any target and a
// pair's force has the same bits whichever target computed it (ARCHITECTURE.md,
// "Determinism").
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "contact_kinematics.hpp"
#include "core/contact_law.hpp"

namespace hopper {

// The arrays the pair pass reads (grains, by index) and writes (pairs, by pair slot).
struct PairArrays {
  const double *x, *y, *vx, *vy, *omega, *radius, *inv_mass;  // per grain
  const std::uint32_t *i, *j;                                 // per pair, i < j
  double *xi, *fx, *fy, *ft;                                  // per pair: spring (in/out), force on i
};

// Pair k: its force on i into fx, fy, ft [k], its spring advanced; apart: all four zero
// (the contact has ended, and its history with it).
template <bool Friction>
inline void pair_force_one(const PairArrays& p, const PairMaterial& mat, double dt, std::size_t k) {
  const std::uint32_t a = p.i[k], b = p.j[k];
  const double* r = p.radius;
  const double dx = p.x[a] - p.x[b], dy = p.y[a] - p.y[b], rs = r[a] + r[b];
  const double d2 = dx * dx + dy * dy;
  if (d2 >= rs * rs) {
    p.xi[k] = 0, p.fx[k] = 0, p.fy[k] = 0, p.ft[k] = 0;
    return;
  }
  const double d = std::sqrt(d2), inv_d = 1.0 / d;
  const double nx = dx * inv_d, ny = dy * inv_d;  // from b to a
  const ContactInput c =
      contact_input<Friction>(rs - d, nx, ny, p.vx[a] - p.vx[b], p.vy[a] - p.vy[b], p.omega[a] * r[a],
                              p.omega[b] * r[b], r[a] * r[b] / rs, 1.0 / (p.inv_mass[a] + p.inv_mass[b]));
  ContactForce f;
  if constexpr (Friction) {
    f = hertz_mindlin(c, mat, dt, p.xi[k]);
  } else {
    double unused = 0;
    PairMaterial m0 = mat;
    m0.mu = 0;
    f = hertz_mindlin(c, m0, dt, unused);
    f.f_t = 0;
  }
  force_xy(f.f_n, f.f_t, nx, ny, p.fx[k], p.fy[k]);
  p.ft[k] = f.f_t;
}

}  // namespace hopper
