// The engine-independent picture of the grains at one instant. Both engines fill it;
// every measurement and every writer reads only this. Grains are ordered by id.
#pragma once
#include <cstdint>
#include <vector>

namespace hopper {

struct Snapshot {
  double time_s = 0;
  std::uint64_t step = 0;
  bool outlet_open = false;
  std::vector<std::uint32_t> id;          // stable grain id, 0..N-1
  std::vector<std::uint32_t> generation;  // times the grain was recycled (a recycled grain is new)
  std::vector<std::uint8_t> species;      // 0 small, 1 big (free scenes: 0)
  std::vector<double> x, y;               // centre, m
  std::vector<double> vx, vy;             // m/s
  std::vector<double> omega;              // rad/s, counter-clockwise
  std::vector<double> radius;             // m
  std::vector<double> mass;               // kg
  std::vector<double> fx, fy;             // net contact force (no gravity), N
  std::vector<double> f_sum;              // sum of contact force magnitudes, grains and walls, N
  // Grain-grain contacts only (walls left out), for the force map's default scalar
  // (measure/fields.hpp): the sum of their force magnitudes, N, and their number. A contact
  // is an overlapping pair (DEM: a listed pair with a non-zero force; Box2D: a touching
  // contact). Replayed dumps carry no per-contact forces: NaN and 0.
  std::vector<double> f_grain_sum;
  std::vector<std::uint32_t> n_grain_contacts;
  std::vector<std::uint8_t> active;       // 0 while waiting in the recycling queue

  std::size_t size() const { return id.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&id, &generation, &n_grain_contacts}) v->resize(n);
    for (auto* v : {&species, &active}) v->resize(n);
    for (auto* v : {&x, &y, &vx, &vy, &omega, &radius, &mass, &fx, &fy, &f_sum, &f_grain_sum}) v->resize(n);
  }
};

// Kinetic energy of the active grains, J: translational 1/2 m v^2 plus rotational
// 1/2 I omega^2 with a disk's I = m r^2 / 2, summed in id order. The one definition:
// both engines (Simulator::kinetic_energy), the observers and the pour's settle
// criterion use it (a grain waiting in the recycling queue is not moving).
inline double kinetic_energy(const Snapshot& s) {
  double e = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.active[k]) continue;
    const double m = s.mass[k], r = s.radius[k], w = s.omega[k];
    e += 0.5 * m * (s.vx[k] * s.vx[k] + s.vy[k] * s.vy[k]) + 0.25 * m * r * r * w * w;
  }
  return e;
}

}  // namespace hopper
