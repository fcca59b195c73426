// Per-grain state as separate contiguous arrays (struct of arrays), SI units.
// Grains are reordered along the cell grid from time to time; `id` is the stable name.
#pragma once
#include <cstdint>
#include <vector>

namespace hopper {

struct GrainState {
  std::vector<double> x, y;          // centre, m
  std::vector<double> vx, vy;        // m/s
  std::vector<double> omega;         // rad/s, counter-clockwise
  std::vector<double> fx, fy;        // total force of the last evaluation (contacts + gravity), N
  std::vector<double> torque;        // N m
  std::vector<double> radius;        // m
  std::vector<double> inv_mass;      // 1/kg
  std::vector<double> inv_inertia;   // 1/(kg m^2), I = m r^2 / 2 (disk)
  std::vector<double> x_built, y_built;  // position at the last neighbour-list build, m
  std::vector<std::uint32_t> id, generation;
  std::vector<std::uint8_t> species, active;
  std::vector<std::uint8_t> fresh;   // recycled since the last build: its history is dropped

  std::size_t size() const { return x.size(); }

  template <class F>
  void for_each_array(F&& f) {
    f(x), f(y), f(vx), f(vy), f(omega), f(fx), f(fy), f(torque), f(radius), f(inv_mass), f(inv_inertia),
        f(x_built), f(y_built), f(id), f(generation), f(species), f(active), f(fresh);
  }
  template <class F>
  void for_each_array(F&& f) const {
    const_cast<GrainState*>(this)->for_each_array(f);
  }
};

}  // namespace hopper
