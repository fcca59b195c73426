// The grains a hopper scene pours (SPEC 2): the count from the fill height, the split
// into small and big so that the big grains' mass fraction is X_B within one grain's
// mass, a random species order, and random non-overlapping batches above the pile.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/rng.hpp"
#include "engine/scene.hpp"
#include "engine/simulator.hpp"

namespace hopper {

struct MixturePlan {
  std::int64_t n_small = 0, n_big = 0;
  std::vector<std::uint8_t> species;  // pour order, shuffled
  std::vector<double> radius;         // per grain in pour order (polydispersity applied)
  double mass_fraction_big = 0;       // realized X_B
};

MixturePlan plan_mixture(const Scene& s, Rng& rng);

// Random sequential addition into [x0, x1] x [y0, y1] until `target_fraction` of its
// area is covered or the plan runs out; grains from `plan` starting at `next`.
// `existing` are disks already present that new grains must not overlap.
std::vector<GrainSpec> pour_batch(const MixturePlan& plan, std::size_t& next, double x0, double y0, double x1,
                                  double y1, double target_fraction, Rng& rng);

}  // namespace hopper
