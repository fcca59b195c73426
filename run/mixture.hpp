// The grains a hopper scene pours (physics.md §2): a pour order of small and big grains whose
// every prefix has the big grains' mass fraction X_B within one grain's mass, and random
// non-overlapping batches above the pile. The pour stops at the fill height.
#pragma once
#include <cstdint>
#include <vector>

#include "core/rng.hpp"
#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace hopper {

struct MixturePlan {
  std::vector<std::uint8_t> species;  // pour order; every prefix has X_B within one grain's mass
  std::vector<double> radius;         // per grain in pour order (polydispersity applied)
  std::int64_t estimated_count = 0;   // grains expected to reach the fill height
};

// Enough grains for any fill (or exactly fill.grain_count); the pour takes a prefix.
MixturePlan plan_mixture(const Scene& s, Rng& rng);

struct MixtureCount {
  std::int64_t n_small = 0, n_big = 0;
  double mass_fraction_big = 0;  // realized X_B
};
MixtureCount count_poured(const MixturePlan& p, std::size_t n);

// Random sequential addition into [x0, x1] x [y0, y1] until `target_fraction` of its
// area (at most `max_area`) is covered or the plan runs out; grains from `plan` from `next`.
std::vector<GrainSpec> pour_batch(const MixturePlan& plan, std::size_t& next, double x0, double y0, double x1,
                                  double y1, double target_fraction, double max_area, Rng& rng);

}  // namespace hopper
