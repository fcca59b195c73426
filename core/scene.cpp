#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hopper {

double Scene::Gravity::effective() const { return g_m_s2 * std::sin(tilt_deg * std::numbers::pi / 180.0); }

double Scene::Gravity::normal() const { return g_m_s2 * std::cos(tilt_deg * std::numbers::pi / 180.0); }

double Scene::small_mass() const {
  const double r = small_radius();
  return grains.density_kg_m3 * std::numbers::pi * r * r * hopper.thickness_m;
}

double Scene::max_diameter() const {
  double d = grains.small_diameter_m;
  if (kind == SceneKind::hopper && grains.big_mass_fraction > 0) d = big_diameter();
  d *= 1.0 + grains.polydispersity;
  for (const auto& g : grains_init) d = std::max(d, g.diameter_m);
  return d;
}

double Scene::min_diameter() const {
  if (kind == SceneKind::free && !grains_init.empty()) {
    double d = grains_init.front().diameter_m;
    for (const auto& g : grains_init) d = std::min(d, g.diameter_m);
    return d;
  }
  return grains.small_diameter_m * (1.0 - grains.polydispersity);
}

}  // namespace hopper
