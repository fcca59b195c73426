#include "packing.hpp"

#include <algorithm>
#include <vector>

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
  const double top = std::max(floor_y, surface_height(s, width, margin));
  return {margin, floor_y + margin, width - margin, top - margin};
}

double surface_height(const Snapshot& s, double width, double bin) {
  const int n = std::max(1, int(width / bin));
  std::vector<double> top(std::size_t(n), -1e300);
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.active[k]) continue;
    const int b = std::clamp(int(s.x[k] / width * n), 0, n - 1);
    top[std::size_t(b)] = std::max(top[std::size_t(b)], s.y[k] + s.radius[k]);
  }
  double sum = 0;
  int used = 0;
  for (double t : top)
    if (t > -1e300) sum += t, ++used;
  return used ? sum / used : -1e300;
}

}  // namespace hopper
