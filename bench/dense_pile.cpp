#include "dense_pile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/rng.hpp"
#include "protocol/mixture.hpp"

namespace hopper::bench {

DensePile build_dense_pile(const Scene& s, double ov) {
  Rng rng(s.seed);
  const MixturePlan plan = plan_mixture(s, rng);
  const double W = s.hopper.width_m, H = s.hopper.height_m, Hb = s.hopper.baffle_height_m;
  const double ds = s.grains.small_diameter_m, dmax = s.max_diameter() * (1 + s.grains.polydispersity);

  DensePile p;
  p.grains.reserve(plan.radius.size());
  // Columns of width >= the largest contact distance: a drop at x meets only grains of
  // its own column and the two beside it.
  const int ncol = std::max(1, int(W / dmax));
  const double colw = W / ncol;
  std::vector<std::vector<std::uint32_t>> col(static_cast<std::size_t>(ncol));
  auto col_of = [&](double x) { return std::clamp(int(x / colw), 0, ncol - 1); };
  // Height at which a disk of radius r dropped at x comes to rest (overlap `ov` with
  // whatever stops it, less with everything else).
  auto rest_y = [&](double x, double r) {
    double y = Hb + r - ov;
    const int c = col_of(x);
    for (int cc = std::max(0, c - 1); cc <= std::min(ncol - 1, c + 1); ++cc)
      for (std::uint32_t k : col[std::size_t(cc)]) {
        const GrainSpec& b = p.grains[k];
        const double dx = x - b.x, rr = r + b.radius - ov;
        if (std::abs(dx) < rr) y = std::max(y, b.y + std::sqrt(rr * rr - dx * dx));
      }
    return y;
  };

  std::size_t next = 0;
  bool full = false;
  for (int row = 0; next < plan.radius.size() && !full; ++row) {
    // Odd rows start half a small diameter in (a triangular lattice for equal sizes), plus
    // a little jitter so that equal sizes do not make a perfect crystal.
    const double offset = (row % 2 ? 0.5 * ds : 0.0) + rng.uniform(0.0, 0.02 * ds);
    bool started = false;
    double x_prev = 0, r_prev = 0;
    while (next < plan.radius.size()) {
      const double r = plan.radius[next];
      const double lo = started ? x_prev + r_prev + r - ov : r - ov + offset;
      if (lo > W - r + ov) break;  // row full: this grain starts the next row
      // Touching its left neighbour (a chain along the row). Searching a little to the
      // right for a lower cradle was tried: it opens gaps in the rows and the pile gets
      // looser (packing 0.72 instead of 0.78 for X_B = 0.5, gamma = 1.2).
      const double best_x = lo, best_y = rest_y(lo, r);
      if (best_y + r > H) {
        full = true;
        break;
      }
      const auto id = std::uint32_t(p.grains.size());
      p.grains.push_back({best_x, best_y, 0, 0, 0, r, plan.species[next]});
      col[std::size_t(col_of(best_x))].push_back(id);
      (plan.species[next] ? p.n_big : p.n_small)++;
      started = true, x_prev = best_x, r_prev = r;
      ++next;
    }
  }
  p.dropped = std::int64_t(plan.radius.size() - next);
  double area = 0, mb = 0, mt = 0;
  for (const auto& g : p.grains) {
    area += std::numbers::pi * g.radius * g.radius;
    mt += g.radius * g.radius, mb += g.species ? g.radius * g.radius : 0;
    p.top_m = std::max(p.top_m, g.y + g.radius);
  }
  p.mass_fraction_big = mt > 0 ? mb / mt : 0;
  p.packing = p.top_m > Hb ? area / (W * (p.top_m - Hb)) : 0;
  return p;
}

std::unique_ptr<DemEngine> make_dense_engine(const Scene& s, const DensePile& pile, int threads, bool outlet_open) {
  auto e = std::make_unique<DemEngine>(s, threads);
  e->add_grains(pile.grains);
  e->set_outlet_open(outlet_open);
  e->rebuild_lists(false);
  return e;
}

}  // namespace hopper::bench
