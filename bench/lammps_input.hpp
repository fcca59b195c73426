// The same dense pile and contact law as a LAMMPS input (GRANULAR package, checked
// against the Debian 12 build, LAMMPS 29 Sep 2021 update 2). The mapping, term by term,
// is in bench/README.md; the numbers are computed here from the Scene so that there is
// one place where our parameters become LAMMPS's.
#pragma once
#include <string>

#include "dense_pile.hpp"
#include "core/scene.hpp"

namespace hopper::bench {

// LAMMPS `damping tsuji` takes a restitution e and uses
// alpha(e) = 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 + 27.467 e^4 - 18.022 e^5 + 4.8218 e^6.
double tsuji_alpha(double e);
// The e whose tsuji_alpha is `alpha` (bisection on [0, 1]; alpha(e) decreases). Throws
// when alpha is outside [alpha(1), alpha(0)].
double tsuji_restitution_for_alpha(double alpha);

struct LammpsContact {  // one pair_coeff / wall line's numbers
  double kn;     // Pa: F_ne = kn a delta, a = sqrt(R* delta)   (ours: (4/3) E*)
  double kt;     // Pa: k_t = kt a                              (ours: S_t / a = 8 G* or 8 E*)
  double alpha;  // eta_n = alpha sqrt(m* kn a)                 (ours: 2 sqrt(5/6) |beta| sqrt(3/2))
  double e_tsuji;// the restitution to give `damping tsuji` so that its alpha is `alpha`
  double xgt;    // eta_t = xgt eta_n                           (ours: sqrt(S_t / S_n))
  double mu;
};
LammpsContact lammps_grain_grain(const Scene& s);
LammpsContact lammps_grain_wall(const Scene& s);

// Writes <dir>/dense.data (the pile, ids from 1) and <dir>/in.dense (the run; the step
// count is the LAMMPS variable `steps`, default `default_steps`).
void write_lammps(const Scene& s, const DensePile& pile, bool outlet_open, const std::string& dir,
                  long default_steps);

}  // namespace hopper::bench
