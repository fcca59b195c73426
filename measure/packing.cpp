#include "packing.hpp"

#include <algorithm>

#include "disk_area.hpp"

namespace hopper {

double packing_fraction(const Snapshot& s, const Rect& r) {
  const double area = (r.x1 - r.x0) * (r.y1 - r.y0);
  if (area <= 0) return 0.0;
  double sum = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.active[k]) sum += disk_rect_area(s.x[k], s.y[k], s.radius[k], r.x0, r.y0, r.x1, r.y1);
  return sum / area;
}

Rect bulk_region(const Snapshot& s, double width, double floor_y, double margin) {
  double top = floor_y;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.active[k]) top = std::max(top, s.y[k] + s.radius[k]);
  return {margin, floor_y + margin, width - margin, top - margin};
}

}  // namespace hopper
