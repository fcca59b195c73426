// Small hopper scenes built in code for the Box2D baseline's tests: a scene from the
// defaults table with a few fields changed, and a pour of random non-overlapping
// grains in batches above the pile (SPEC 5, steps 1-3), so a test starts from a
// settled, disordered pile in a few hundred milliseconds of wall time.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/material.hpp"
#include "core/rng.hpp"
#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace b2test {
using namespace hopper;

// length_scale 0 keeps the defaults table's value (so the tests follow the table).
inline Scene small_hopper(double width_mm, double height_mm, double outlet_mm, double big_mass_fraction,
                          double length_scale = 0) {
  Scene s = default_scene();
  s.source = "box2d-test";
  s.kind = SceneKind::hopper;
  s.hopper.width_m = width_mm * 1e-3;
  s.hopper.height_m = height_mm * 1e-3;
  s.hopper.baffle_height_m = 10e-3;
  s.hopper.outlet_m = outlet_mm * 1e-3;
  s.grains.big_mass_fraction = big_mass_fraction;
  if (length_scale > 0) s.box2d.length_scale = length_scale;
  return s;
}

// Grains of both kinds at random with a probability that gives a big-grain mass
// fraction X_B on average.
inline double draw_radius(const Scene& s, Rng& rng) {
  const double xb = s.grains.big_mass_fraction, g2 = s.grains.size_ratio * s.grains.size_ratio;
  if (xb <= 0) return s.small_radius();
  if (xb >= 1) return 0.5 * s.big_diameter();
  const double ratio = xb / ((1 - xb) * g2);  // n_B / n_S
  return rng.uniform() < ratio / (1 + ratio) ? 0.5 * s.big_diameter() : s.small_radius();
}

// Random non-overlapping grains at rest in [r, W - r] x [y0, y1], clear of `others`
// (x, y, r) and of each other, at about `packing` area fraction.
inline std::vector<GrainSpec> random_batch(const Scene& s, Rng& rng, int max_count, double y0, double y1,
                                           std::vector<std::array<double, 3>>& others, double packing = 0.3) {
  std::vector<GrainSpec> out;
  const double W = s.hopper.width_m, rs = s.small_radius();
  const int target = std::min<int>(max_count, int(packing * W * (y1 - y0) / (std::numbers::pi * 1.2 * rs * rs)));
  for (int tries = 0; int(out.size()) < target && tries < 200 * target; ++tries) {
    const double r = draw_radius(s, rng);
    const double x = rng.uniform(r, W - r), y = rng.uniform(y0 + r, y1 - r);
    bool free = true;
    for (const auto& o : others)
      if (std::hypot(x - o[0], y - o[1]) < r + o[2]) {
        free = false;
        break;
      }
    if (!free) continue;
    others.push_back({x, y, r});
    out.push_back({x, y, 0, 0, 0, r, std::uint8_t(r > rs * 1.0001)});
  }
  return out;
}

// Pours `n` grains into the closed hopper in batches from above the pile, then lets
// them settle until the kinetic energy per grain is below ke (units m_S g* d_S) or
// settle_s has passed. Returns the settling time used.
inline double pour(Simulator& e, const Scene& s, int n, std::uint64_t seed, double ke = 1e-3, double settle_s = 1.0) {
  Rng rng(seed);
  const double dmax = s.max_diameter(), H = s.hopper.height_m, Hb = s.hopper.baffle_height_m;
  int added = 0;
  Snapshot snap;
  for (int batch = 0; added < n && batch < 200; ++batch) {
    const double top = std::max(Hb, e.grain_count() ? e.max_grain_top() : Hb);
    const double y0 = top + 0.5 * dmax, y1 = H - dmax;
    if (y1 - y0 > 4 * dmax) {
      e.snapshot(snap);
      std::vector<std::array<double, 3>> others;
      for (std::size_t i = 0; i < snap.size(); ++i)
        if (snap.y[i] > y0 - dmax) others.push_back({snap.x[i], snap.y[i], snap.radius[i]});
      const auto b = random_batch(s, rng, n - added, y0, y1, others);
      e.add_grains(b);
      added += int(b.size());
    }
    e.advance(0.05);
  }
  const double unit = s.small_mass() * s.gravity.effective() * s.grains.small_diameter_m;
  double t = 0;
  for (; t < settle_s; t += 0.02) {
    if (e.kinetic_energy() / double(e.grain_count()) < ke * unit) break;
    e.advance(0.02);
  }
  return t;
}

// The grains of a snapshot as a fresh fill (same positions, at rest).
inline std::vector<GrainSpec> as_fill(const Snapshot& s) {
  std::vector<GrainSpec> g;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.active[i]) g.push_back({s.x[i], s.y[i], 0, 0, 0, s.radius[i], s.species[i]});
  return g;
}

inline std::uint64_t total_generation(const Snapshot& s) {
  std::uint64_t n = 0;
  for (auto g : s.generation) n += g;
  return n;
}

}  // namespace b2test
