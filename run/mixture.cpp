#include "run/mixture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hopper {

MixturePlan plan_mixture(const Scene& s, Rng& rng) {
  MixturePlan p;
  const double xb = s.grains.big_mass_fraction, g2 = s.grains.size_ratio * s.grains.size_ratio;
  // Number fraction of big grains from their mass fraction (masses scale as gamma^2).
  const double nb_frac = xb >= 1 ? 1.0 : (xb / g2) / (xb / g2 + (1 - xb));
  const double rs = s.small_radius();
  const double mean_area = std::numbers::pi * rs * rs * ((1 - nb_frac) + nb_frac * g2);
  std::int64_t n = s.fill.grain_count;
  if (n == 0) {
    // The pour stops at the fill height; plan for a hexagonally packed hopper, the most that fits.
    const double area = s.hopper.width_m * (s.fill.fill_height_m - s.hopper.baffle_height_m);
    p.estimated_count = std::max<std::int64_t>(1, std::llround(s.fill.fill_packing_estimate * area / mean_area));
    n = std::llround(0.9069 * s.hopper.width_m * (s.hopper.height_m - s.hopper.baffle_height_m) / mean_area) + 1;
  } else {
    p.estimated_count = n;
  }
  // Species by error diffusion on mass: every prefix of the pour order has X_B within one
  // grain's mass, so the pour may stop anywhere. Positions are random, so is the mixture.
  p.species.resize(std::size_t(n));
  double mb = 0, mt = 0;
  for (auto& sp : p.species) {
    const double fb = (mb + g2) / (mt + g2), fs = mb / (mt + 1.0);
    sp = std::abs(fb - xb) < std::abs(fs - xb) ? 1 : 0;
    mb += sp ? g2 : 0, mt += sp ? g2 : 1.0;
  }
  p.radius.resize(p.species.size());
  const double poly = s.grains.polydispersity;
  for (std::size_t k = 0; k < p.species.size(); ++k) {
    const double d = p.species[k] ? s.big_diameter() : s.grains.small_diameter_m;
    p.radius[k] = 0.5 * d * (poly > 0 ? 1.0 + poly * rng.uniform(-1.0, 1.0) : 1.0);
  }
  return p;
}

MixtureCount count_poured(const MixturePlan& p, std::size_t n) {
  MixtureCount c;
  double mb = 0, mt = 0;
  for (std::size_t k = 0; k < n && k < p.species.size(); ++k) {
    const double m = p.radius[k] * p.radius[k];
    mt += m, mb += p.species[k] ? m : 0;
    (p.species[k] ? c.n_big : c.n_small)++;
  }
  c.mass_fraction_big = mt > 0 ? mb / mt : 0;
  return c;
}

std::vector<GrainSpec> pour_batch(const MixturePlan& plan, std::size_t& next, double x0, double y0, double x1,
                                  double y1, double target_fraction, double max_area, Rng& rng) {
  std::vector<GrainSpec> out;
  if (x1 <= x0 || y1 <= y0) return out;
  // A hash grid of cell = the largest diameter keeps the overlap test local.
  double rmax = 0;
  for (double r : plan.radius) rmax = std::max(rmax, r);
  const double cell = 2 * rmax;
  const int nx = std::max(1, int((x1 - x0) / cell) + 1), ny = std::max(1, int((y1 - y0) / cell) + 1);
  std::vector<std::vector<std::uint32_t>> grid(std::size_t(nx) * ny);
  const double target = std::min(target_fraction * (x1 - x0) * (y1 - y0), max_area);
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
