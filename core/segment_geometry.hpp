// Closest point of a wall segment to a grain centre: contact on both faces and at the
// end points comes out of one formula.
#pragma once
#include <algorithm>

#include "scene.hpp"

namespace hopper {

struct Point {
  double x, y;
};

inline Point closest_point(const Segment& s, double px, double py) {
  const double ex = s.x1_m - s.x0_m, ey = s.y1_m - s.y0_m;
  const double len2 = ex * ex + ey * ey;
  const double u = std::clamp(((px - s.x0_m) * ex + (py - s.y0_m) * ey) / len2, 0.0, 1.0);
  return {s.x0_m + u * ex, s.y0_m + u * ey};
}

}  // namespace hopper
