#include "mixture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hopper {

MixturePlan plan_mixture(const Scene& s, Rng& rng) {
  MixturePlan p;
  const double xb = s.grains.big_mass_fraction, g2 = s.grains.size_ratio * s.grains.size_ratio;
  // Number fraction of big grains from their mass fraction (masses scale as gamma^2).
  const double nb_frac = xb >= 1 ? 1.0 : (xb / g2) / (xb / g2 + (1 - xb));
  std::int64_t n = s.fill.grain_count;
  if (n == 0) {
    const double rs = s.small_radius();
    const double mean_area = std::numbers::pi * rs * rs * ((1 - nb_frac) + nb_frac * g2);
    const double area = s.hopper.width_m * (s.fill.fill_height_m - s.hopper.baffle_height_m);
    n = std::max<std::int64_t>(1, std::llround(s.fill.fill_packing_estimate * area / mean_area));
  }
  p.n_big = std::llround(double(n) * nb_frac);
  p.n_small = n - p.n_big;
  p.species.assign(std::size_t(p.n_small), 0);
  p.species.insert(p.species.end(), std::size_t(p.n_big), 1);
  for (std::size_t k = p.species.size(); k > 1; --k) std::swap(p.species[k - 1], p.species[rng.below(k)]);
  p.radius.resize(p.species.size());
  const double poly = s.grains.polydispersity;
  for (std::size_t k = 0; k < p.species.size(); ++k) {
    const double d = p.species[k] ? s.big_diameter() : s.grains.small_diameter_m;
    p.radius[k] = 0.5 * d * (poly > 0 ? 1.0 + poly * rng.uniform(-1.0, 1.0) : 1.0);
  }
  double mb = 0, mt = 0;
  for (std::size_t k = 0; k < p.radius.size(); ++k) {
    const double m = p.radius[k] * p.radius[k];
    mt += m, mb += p.species[k] ? m : 0;
  }
  p.mass_fraction_big = mt > 0 ? mb / mt : 0;
  return p;
}

std::vector<GrainSpec> pour_batch(const MixturePlan& plan, std::size_t& next, double x0, double y0, double x1,
                                  double y1, double target_fraction, Rng& rng) {
  std::vector<GrainSpec> out;
  if (x1 <= x0 || y1 <= y0) return out;
  // A hash grid of cell = the largest diameter keeps the overlap test local.
  double rmax = 0;
  for (double r : plan.radius) rmax = std::max(rmax, r);
  const double cell = 2 * rmax;
  const int nx = std::max(1, int((x1 - x0) / cell) + 1), ny = std::max(1, int((y1 - y0) / cell) + 1);
  std::vector<std::vector<std::uint32_t>> grid(std::size_t(nx) * ny);
  const double target = target_fraction * (x1 - x0) * (y1 - y0);
  double covered = 0;
  int failures = 0;
  while (next < plan.radius.size() && covered < target && failures < 2000) {
    const double r = plan.radius[next];
    if (x1 - x0 < 2 * r || y1 - y0 < 2 * r) break;
    const double x = rng.uniform(x0 + r, x1 - r), y = rng.uniform(y0 + r, y1 - r);
    const int cx = std::min(nx - 1, int((x - x0) / cell)), cy = std::min(ny - 1, int((y - y0) / cell));
    bool ok = true;
    for (int oy = -1; oy <= 1 && ok; ++oy)
      for (int ox = -1; ox <= 1 && ok; ++ox) {
        const int gx = cx + ox, gy = cy + oy;
        if (gx < 0 || gy < 0 || gx >= nx || gy >= ny) continue;
        for (std::uint32_t k : grid[std::size_t(gy) * nx + gx]) {
          const double dx = x - out[k].x, dy = y - out[k].y, rr = r + out[k].radius;
          if (dx * dx + dy * dy < rr * rr) {
            ok = false;
            break;
          }
        }
      }
    if (!ok) {
      ++failures;
      continue;
    }
    failures = 0;
    grid[std::size_t(cy) * nx + cx].push_back(std::uint32_t(out.size()));
    out.push_back({x, y, 0, 0, 0, r, plan.species[next]});
    covered += std::numbers::pi * r * r;
    ++next;
  }
  return out;
}

}  // namespace hopper
