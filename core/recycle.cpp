#include "recycle.hpp"

#include <algorithm>
#include <cmath>

namespace hopper {

std::optional<double> free_spot_x(double x, double y, double r, std::span<const Disk> others, double xmin,
                                  double xmax, double gap) {
  const double lo = xmin + r, hi = xmax - r;
  if (hi < lo) return std::nullopt;
  auto is_free = [&](double cx) {
    for (const Disk& d : others) {
      const double dx = cx - d.x, dy = y - d.y, rr = r + d.r + gap;
      if (dx * dx + dy * dy < rr * rr) return false;
    }
    return true;
  };
  const double step = 0.25 * r;
  const double x0 = std::clamp(x, lo, hi);
  const int n = static_cast<int>(std::ceil((hi - lo) / step)) + 1;
  for (int k = 0; k <= n; ++k) {
    for (int sgn : {+1, -1}) {
      if (k == 0 && sgn < 0) continue;
      const double cx = x0 + sgn * k * step;
      if (cx < lo || cx > hi) continue;
      if (is_free(cx)) return cx;
    }
  }
  return std::nullopt;
}

std::vector<std::uint32_t> reentry_order(std::span<const std::uint32_t> ids) {
  std::vector<std::uint32_t> v(ids.begin(), ids.end());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace hopper
