// The same dense pile and contact law as a LAMMPS input, for the timing comparison
// (bench/lammps_compare.sh). The mapping of our parameters to LAMMPS's lives in
// interop/lammps_export.hpp, shared with `hopper export lammps`; bench/README.md
// explains it term by term.
#pragma once
#include <string>

#include "dense_pile.hpp"
#include "core/scene.hpp"
#include "interop/lammps_export.hpp"

namespace hopper::bench {

using hopper::LammpsContact;
using hopper::lammps_grain_grain;
using hopper::lammps_grain_wall;
using hopper::tsuji_alpha;
using hopper::tsuji_restitution_for_alpha;

// Writes <dir>/dense.data (the pile, ids from 1) and <dir>/in.dense (the run; the step
// count is the LAMMPS variable `steps`, default `default_steps`). No recycling: the box
// reaches H below the floor, so grains leaving the outlet fall freely for the whole run.
void write_lammps(const Scene& s, const DensePile& pile, bool outlet_open, const std::string& dir,
                  long default_steps);

}  // namespace hopper::bench
