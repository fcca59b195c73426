// A dense, nearly settled pile built geometrically in milliseconds (benchmarks only):
// grains are laid row by row on the closed floor, each touching its left neighbour and
// dropped straight down until it meets a grain or the floor. Equal sizes give a slightly
// perturbed triangular lattice (packing 0.89); a mixture gives the same lattice
// disordered by the sizes (0.78 for X_B = 0.5, gamma = 1.2), not yet at rest: grains
// that landed on a single grain roll into a cradle in the first milliseconds. A grain
// overlaps what it rests on by the static Hertz overlap of the weight above it (a
// Janssen estimate), and everything else by less, so no pour or settle is needed.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/dem_engine.hpp"
#include "engine/scene.hpp"
#include "engine/simulator.hpp"

namespace hopper::bench {

struct DensePile {
  std::vector<GrainSpec> grains;  // id order
  std::int64_t n_small = 0, n_big = 0;
  std::int64_t dropped = 0;       // planned grains that did not fit below the hopper top
  double mass_fraction_big = 0;   // realized X_B
  double top_m = 0;               // highest grain top
  double packing = 0;             // grain area / (W x (top - Hb))
};

// The grain count and species order come from the scene (plan_mixture with scene.seed);
// grains that do not fit below the hopper top are left out (`dropped`). load_scale
// multiplies the estimated load behind each overlap (0: grains just touch).
DensePile build_dense_pile(const Scene& s, double load_scale = 1.0);

// A DEM engine holding the pile; outlet open or closed. The lists are built.
std::unique_ptr<DemEngine> make_dense_engine(const Scene& s, const DensePile& pile, int threads, bool outlet_open);

}  // namespace hopper::bench
