// The hopper's walls as segments (physics.md §1), shared by both engines. Closed: side walls
// and one floor across the whole width at Hb (one segment, so a grain over the outlet
// edge is not touched twice). Open: side walls and the two baffles. Explicit
// [[wall]] segments of the scene come after these.
#pragma once
#include <vector>

#include "scene.hpp"

namespace hopper {

std::vector<Segment> scene_walls(const Scene& s, bool outlet_open);

}  // namespace hopper
