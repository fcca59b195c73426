// A dense pile built geometrically in a fraction of a second (benchmarks only), so that
// no pour or settle is needed. Two layouts:
//  - deposit (default): sequential deposition with rolling (Visscher-Bolsterli): each
//    grain falls at a random x and rolls until two grains (or a grain and the floor or a
//    wall) hold it from both sides. Every grain is supported, grains just touch, and
//    gravity loads the contacts in the first few hundred steps. Packing about 0.80 for
//    X_B = 0.5, gamma = 1.2 (the paper's settled pile: 0.83).
//  - lattice: rows laid on the floor, each grain touching its left neighbour and dropped
//    straight down; equal sizes give a slightly perturbed triangular lattice (0.89), a
//    mixture the same lattice disordered by the sizes (0.78). Each grain overlaps what it
//    rests on by the static Hertz overlap of the weight above it (a Janssen estimate,
//    times load_scale). For a mixture it is not mechanically stable: grains that landed
//    on the top of a single grain roll off, and the pile collapses (bench/README.md).
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/dem_engine.hpp"
#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace hopper::bench {

struct DensePile {
  std::vector<GrainSpec> grains;  // id order
  std::int64_t n_small = 0, n_big = 0;
  std::int64_t dropped = 0;       // fill.grain_count mode: grains that did not fit below the hopper top
  double mass_fraction_big = 0;   // realized X_B
  double top_m = 0;               // highest grain top
  double packing = 0;             // grain area / (W x (top - Hb))
};

// The species order comes from the scene (plan_mixture with scene.seed). As the pour,
// the pile stops at the fill height (the first grain that would rest with its centre
// above fill.fill_height_mm is not placed), or after exactly fill.grain_count grains
// when that is set; then grains that do not fit below the hopper top are `dropped`. load_scale
// multiplies the estimated load behind each lattice overlap (0: grains just touch).
enum class DenseLayout { deposit, lattice };
DensePile build_dense_pile(const Scene& s, DenseLayout layout = DenseLayout::deposit, double load_scale = 1.0);

// A DEM engine holding the pile; outlet open or closed. The lists are built, with the
// grains sorted along the cell grid.
std::unique_ptr<DemEngine> make_dense_engine(const Scene& s, const DensePile& pile, int threads, bool outlet_open);

}  // namespace hopper::bench
