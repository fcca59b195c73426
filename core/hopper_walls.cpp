#include "hopper_walls.hpp"

namespace hopper {

std::vector<Segment> scene_walls(const Scene& s, bool outlet_open) {
  std::vector<Segment> w;
  if (s.kind == SceneKind::hopper) {
    const auto& h = s.hopper;
    w.push_back({0, 0, 0, h.height_m});
    w.push_back({h.width_m, 0, h.width_m, h.height_m});
    const double a = 0.5 * (h.width_m - h.outlet_m), b = 0.5 * (h.width_m + h.outlet_m);
    if (!outlet_open || h.outlet_m <= 0) {
      w.push_back({0, h.baffle_height_m, h.width_m, h.baffle_height_m});
    } else {
      w.push_back({0, h.baffle_height_m, a, h.baffle_height_m});
      w.push_back({b, h.baffle_height_m, h.width_m, h.baffle_height_m});
    }
  }
  w.insert(w.end(), s.walls.begin(), s.walls.end());
  return w;
}

}  // namespace hopper
