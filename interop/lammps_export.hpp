// Our scene as a LAMMPS input (GRANULAR package, checked against the Debian 12 build,
// LAMMPS 29 Sep 2021 update 2): the one place where our contact law, masses, walls and
// time step become LAMMPS's numbers. Used by `hopper export lammps` (a hopper run with
// recycling and dumps, docs/lammps.md) and by bench/lammps_input (the timing deck). The
// mapping, term by term, is in bench/README.md.
#pragma once
#include <span>
#include <vector>
#include <string>

#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace hopper {

// LAMMPS `damping tsuji` takes a restitution e and uses
// alpha(e) = 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 + 27.467 e^4 - 18.022 e^5 + 4.8218 e^6.
double tsuji_alpha(double e);
// The e whose tsuji_alpha is `alpha` (bisection on [0, 1]; alpha(e) decreases). Throws
// InputError when alpha is outside [alpha(1), alpha(0)].
double tsuji_restitution_for_alpha(double alpha);

struct LammpsContact {  // one pair_coeff / wall line's numbers
  double kn;      // Pa: F_ne = kn a delta, a = sqrt(R* delta)   (ours: (4/3) E*)
  double kt;      // Pa: k_t = kt a                              (ours: S_t / a = 8 G* or 8 E*)
  double alpha;   // eta_n = alpha sqrt(m* kn a)                 (ours: 2 sqrt(5/6) |beta| sqrt(3/2))
  double e_tsuji; // the restitution to give `damping tsuji` so that its alpha is `alpha`
  double xgt;     // eta_t = xgt eta_n                           (ours: sqrt(S_t / S_n))
  double mu;
};
LammpsContact lammps_grain_grain(const Scene& s);
LammpsContact lammps_grain_wall(const Scene& s);

// "hertz KN E tangential mindlin KT XGT MU damping tsuji [limit_damping]": the model
// arguments of `pair_coeff * *` and of `fix wall/gran ... granular`.
std::string lammps_granular_model(const LammpsContact& c, bool limit_damping);

// Throws InputError (naming `who`) for what the translation cannot represent: a free
// scene, explicit [[wall]] segments, polydisperse grains (masses are set per type).
void require_lammps_translatable(const Scene& s, const std::string& who);

struct LammpsBox {
  double xlo, xhi, ylo, yhi, zlo, zhi;  // m
};

// The data file (atom_style sphere): ids from 1 in the order given, type 1 small and 2
// big, diameter, density, x, y, z = 0, and a Velocities section (vx, vy, omega_z). The
// masses are set per type in the deck (`lammps_model_lines`): the density column's
// meaning in 2D differs between LAMMPS versions.
void write_lammps_data(const std::string& path, const Scene& s, std::span<const GrainSpec> grains,
                       const LammpsBox& box, const std::string& title);

// The deck lines shared by every input: units, 2D, the per-type disk masses
// (rho pi r^2 T), the neighbour skin, the pair style and the side walls. `data_file` is
// read with read_data; `boundary` is LAMMPS's (e.g. "f f p" or "f p p").
std::string lammps_model_lines(const Scene& s, const std::string& data_file, const std::string& boundary);

// The baffles as `fix wall/gran/region` on blocks kThinBaffle_dS * d_S thick whose top
// face is y = Hb (ours: zero-thickness segments, contact on both faces and end points;
// a block's corners act as the end points). Outlet closed: one block over the width.
std::string lammps_baffle_lines(const Scene& s, bool outlet_open, double zhalf_m);
inline constexpr double kThinBaffle_dS = 1e-3;

// The time integration lines: nve/sphere disc (I = m r^2 / 2), gravity g* along -y,
// enforce2d, the time step.
std::string lammps_integration_lines(const Scene& s);

// `hopper export lammps`: DIR/data.hopper (the pile, with velocities) and DIR/in.hopper,
// the opened hopper run over run.transient_s + run.duration_s with recycling through a
// periodic y boundary (y in [0, H]) and one dump every run.sample_interval_s into
// DIR/dump/dump.STEP.txt (columns id type x y vx vy radius omegaz fx fy). Returns the
// number of steps of the run.
struct LammpsRunPlan {
  std::int64_t steps = 0, dump_every = 0;
};
LammpsRunPlan lammps_run_plan(const Scene& s);
LammpsRunPlan write_lammps_hopper_run(const Scene& s, std::span<const GrainSpec> pile, const std::string& dir,
                                      const std::string& pile_from);

}  // namespace hopper

namespace hopper {

// The settled pile to export: `pile_path` (our pile.bin) loaded into an engine of that
// name, or, when empty, our own fill (pour and settle, as `hopper fill`; it writes
// dir/pile.bin and dir/fill.json). The active grains, in id order.
std::vector<GrainSpec> settled_pile_grains(const Scene& s, const std::string& engine, const std::string& pile_path,
                                           const std::string& dir, bool progress);

}  // namespace hopper
