// Validation of a DEM state read from a file (pile or checkpoint), before the engine uses it.
// The engine trusts its own arrays (no bounds checks in the step loop), so everything it
// indexes with, divides by or bins into cells must be checked here: array lengths, ids,
// list indices, finite values, radii and masses against the scene, and overlaps.
// Any failure throws std::runtime_error naming what is wrong; the protocol adds the path.
#pragma once
#include <cstdint>
#include <vector>

#include "core/scene.hpp"
#include "grain_state.hpp"
#include "neighbor_list.hpp"

namespace hopper {

struct DemStateCounters {  // the engine's scalars saved with the arrays
  std::uint64_t step = 0, builds_since_sort = 0;
  bool need_build = true;  // lists are stale: only what a rebuild reads from them is used
  double max_disp2_m2 = 0;
};

// Diameter range of the grains a scene can hold, m: [d_min, d_max].
struct DiameterRange {
  double min_m, max_m;
};
DiameterRange scene_diameter_range(const Scene& s);

// Throws std::runtime_error("state file is corrupt: ...") at the first inconsistency.
// `wall_count` is the number of walls for the saved outlet state.
void check_dem_state(const Scene& scene, const GrainState& g, const PairList& pairs, const WallList& walls,
                     std::size_t wall_count, const std::vector<std::uint32_t>& queue, const DemStateCounters& c);

// The largest overlap between two active grains, as a fraction of the smaller radius
// (0 when none touch), found by a sweep along x: O(n log n + n k), k grains per strip.
double max_active_overlap_fraction(const GrainState& g);

}  // namespace hopper
