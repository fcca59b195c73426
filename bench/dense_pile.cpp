#include "dense_pile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/material.hpp"
#include "core/rng.hpp"
#include "run/mixture.hpp"

namespace hopper::bench {

namespace {

// Columns of width >= the largest contact distance: a grain dropped at x meets only grains
// of its own column and the ones beside it.
struct Columns {
  int n;
  double w;
  std::vector<std::vector<std::uint32_t>> items;
  Columns(double width, double dmax) : n(std::max(1, int(width / dmax))), w(width / n), items(std::size_t(n)) {}
  int of(double x) const { return std::clamp(int(x / w), 0, n - 1); }
  void add(double x, std::uint32_t id) { items[std::size_t(of(x))].push_back(id); }
  template <class F>
  void near(double x, int reach, F&& f) const {
    const int c = of(x);
    for (int cc = std::max(0, c - reach); cc <= std::min(n - 1, c + reach); ++cc)
      for (std::uint32_t k : items[std::size_t(cc)]) f(k);
  }
};

void finish(const Scene& s, DensePile& p) {
  const double W = s.hopper.width_m, Hb = s.hopper.baffle_height_m;
  double area = 0, mb = 0, mt = 0;
  p.top_m = 0;
  for (const auto& g : p.grains) {
    area += std::numbers::pi * g.radius * g.radius;
    mt += g.radius * g.radius, mb += g.species ? g.radius * g.radius : 0;
    p.top_m = std::max(p.top_m, g.y + g.radius);
  }
  p.mass_fraction_big = mt > 0 ? mb / mt : 0;
  p.packing = p.top_m > Hb ? area / (W * (p.top_m - Hb)) : 0;
}

// Sequential deposition with rolling (Visscher and Bolsterli 1972, in 2D): a grain falls
// at a random x until it meets a grain, rolls down over it until it meets a second one,
// the floor or a wall, and stays where it is held from both sides; otherwise it rolls on
// over the new one, or falls again past the equator. Grains end exactly touching.
DensePile lay_deposit(const Scene& s, const MixturePlan& plan, Rng& rng) {
  const double W = s.hopper.width_m, H = s.hopper.height_m, Hb = s.hopper.baffle_height_m;
  const double Hp = s.fill.fill_height_m;
  const bool by_count = s.fill.grain_count > 0;  // else the plan has grains to spare
  const double dmax = s.max_diameter() * (1 + s.grains.polydispersity);
  constexpr double eps = 1e-12;  // m, or rad: round-off guard for "touching"
  constexpr int kFloor = -1;
  DensePile p;
  p.grains.reserve(plan.radius.size());
  Columns cols(W, dmax);
  auto near = [&](double x, int reach, auto&& f) { cols.near(x, reach, f); };

  std::size_t next = 0;
  for (; next < plan.radius.size(); ++next) {
    const double r = plan.radius[next];
    // Falling straight down from height y at x: the first grain met (or the floor).
    auto fall = [&](double x, double y, double& y_hit) {
      int who = kFloor;
      y_hit = Hb + r;
      near(x, 1, [&](std::uint32_t k) {
        const GrainSpec& b = p.grains[k];
        const double dx = x - b.x, rr = r + b.radius;
        if (std::abs(dx) >= rr) return;
        const double h = b.y + std::sqrt(rr * rr - dx * dx);
        if (h <= y + eps && h > y_hit) y_hit = h, who = int(k);
      });
      return who;
    };
    double x = rng.uniform(r, W - r), y = 2 * H;
    int a = fall(x, y, y);
    bool placed = false;
    for (int it = 0; it < 1000 && !placed; ++it) {
      if (a == kFloor) {
        placed = true;  // on the flat floor
        break;
      }
      // Roll over grain a, away from its top, until something stops the grain.
      const GrainSpec A = p.grains[std::size_t(a)];
      const double ra = r + A.radius;
      const double phi0 = std::atan2(x - A.x, y - A.y);  // from the vertical, + to the right
      const double sgn = phi0 > 0 ? 1.0 : phi0 < 0 ? -1.0 : (rng.uniform() < 0.5 ? -1.0 : 1.0);
      double best = std::numbers::pi / 2;  // |phi| reached; the equator by default
      int hit = -2;                        // -2 equator, -1 floor, -3 wall, >= 0 a grain
      double qx = 0, qy = 0;
      near(A.x, 2, [&](std::uint32_t k) {
        if (int(k) == a) return;
        const GrainSpec& b = p.grains[k];
        const double rb = r + b.radius, dx = b.x - A.x, dy = b.y - A.y, d = std::hypot(dx, dy);
        if (d >= ra + rb || d <= std::abs(ra - rb)) return;
        const double u = (ra * ra - rb * rb + d * d) / (2 * d), h = std::sqrt(std::max(0.0, ra * ra - u * u));
        for (double side : {-1.0, 1.0}) {
          const double px = A.x + (u * dx - side * h * dy) / d, py = A.y + (u * dy + side * h * dx) / d;
          const double phi = std::atan2(px - A.x, py - A.y), t = sgn * phi;
          // Only where the grain moves into b (not where it leaves a grain it touches).
          const double tx = sgn * std::cos(phi), ty = -sgn * std::sin(phi);
          if (t > sgn * phi0 - 1e-9 && t < best && tx * (b.x - px) + ty * (b.y - py) > 0)
            best = t, hit = int(k), qx = px, qy = py;
        }
      });
      const double cf = (Hb + r - A.y) / ra;  // the floor, reached on the arc where cos(phi) = cf
      if (cf >= 0 && cf <= 1 && std::acos(cf) > sgn * phi0 + eps && std::acos(cf) < best)
        best = std::acos(cf), hit = -1, qx = A.x + sgn * ra * std::sin(best), qy = Hb + r;
      const double sw = ((sgn > 0 ? W - r : r) - A.x) / ra * sgn;  // a side wall: sin(|phi|) = sw
      if (sw >= 0 && sw <= 1 && std::asin(sw) > sgn * phi0 + eps && std::asin(sw) < best)
        best = std::asin(sw), hit = -3, qx = sgn > 0 ? W - r : r, qy = A.y + ra * std::cos(best);
      if (hit == -2) {  // past the equator: free fall again
        x = A.x + sgn * (ra + eps), y = A.y;
        a = fall(x, y, y);
        continue;
      }
      x = qx, y = qy;
      if (hit == -1 || hit == -3) {
        placed = true;
        break;
      }
      const GrainSpec& B = p.grains[std::size_t(hit)];
      if ((A.x - x) * (B.x - x) < 0) {
        placed = true;  // held from both sides
        break;
      }
      a = hit;  // both supports on one side: roll on over the new one
    }
    if (y + r > H) break;                   // the hopper is full
    if (!by_count && y > Hp) break;         // the fill height is reached, as the pour stops there
    const auto id = std::uint32_t(p.grains.size());
    p.grains.push_back({x, y, 0, 0, 0, r, plan.species[next]});
    cols.add(x, id);
    (plan.species[next] ? p.n_big : p.n_small)++;
  }
  p.dropped = by_count ? std::int64_t(plan.radius.size() - next) : 0;
  finish(s, p);
  return p;
}

// Lays the grains of `plan` given an estimate of the pile top (for the load at depth).
DensePile lay_lattice(const Scene& s, const MixturePlan& plan, Rng rng, double top_est, double load_scale) {
  const double W = s.hopper.width_m, H = s.hopper.height_m, Hb = s.hopper.baffle_height_m;
  const double Hp = s.fill.fill_height_m;
  const bool by_count = s.fill.grain_count > 0;
  const double ds = s.grains.small_diameter_m, dmax = s.max_diameter() * (1 + s.grains.polydispersity);
  const PairMaterial gg = grain_grain_material(s), gw = grain_wall_material(s);

  // Static overlap of a contact at height y: the vertical stress at that depth (Janssen,
  // K = 0.5, saturating at lambda = W / (2 K mu_wall); hydrostatic without wall friction),
  // carried by a grain's width on two contacts at 30 degrees from the vertical, put into
  // the Hertz law F = (4/3) E* sqrt(R*) delta^{3/2}.
  const double rho_bulk = 0.8 * s.grains.density_kg_m3, gs = s.gravity.effective(), T = s.hopper.thickness_m;
  const double lambda = s.material.wall_friction > 0 ? W / (2 * 0.5 * s.material.wall_friction) : 1e300;
  auto overlap = [&](double y, double d_i, double r_eff, double e_star) {
    const double h = std::max(0.0, top_est - y);
    const double sigma = rho_bulk * gs * (lambda < 1e299 ? lambda * (1 - std::exp(-h / lambda)) : h);
    const double f = load_scale * sigma * d_i * T / std::sqrt(3.0);
    return std::cbrt(std::pow(f / (4.0 / 3.0 * e_star * std::sqrt(r_eff)), 2.0));
  };

  DensePile p;
  p.grains.reserve(plan.radius.size());
  Columns cols(W, dmax);
  // Height at which a disk of radius r dropped at x comes to rest: it overlaps whatever
  // stops it by that contact's static overlap, everything else by less.
  auto rest_y = [&](double x, double r) {
    double y = Hb + r - overlap(Hb + r, 2 * r, r, gw.e_star);
    cols.near(x, 1, [&](std::uint32_t k) {
      const GrainSpec& b = p.grains[k];
      const double rr0 = r + b.radius, dx = x - b.x;
      if (std::abs(dx) >= rr0) return;
      const double rr = rr0 - overlap(b.y + rr0, 2 * r, r * b.radius / rr0, gg.e_star);
      if (std::abs(dx) < rr) y = std::max(y, b.y + std::sqrt(rr * rr - dx * dx));
    });
    return y;
  };

  std::size_t next = 0;
  bool full = false;
  for (int row = 0; next < plan.radius.size() && !full; ++row) {
    // Odd rows start half a small diameter in (a triangular lattice for equal sizes), plus
    // a little jitter so that equal sizes do not make a perfect crystal.
    const double offset = (row % 2 ? 0.5 * ds : 0.0) + rng.uniform(0.0, 0.02 * ds);
    bool started = false;
    double x_prev = 0, y_prev = 0, r_prev = 0;
    while (next < plan.radius.size()) {
      const double r = plan.radius[next];
      // Touching its left neighbour (a chain along the row). Searching a little to the
      // right for a lower cradle was tried: it opens gaps in the rows and the pile gets
      // looser (packing 0.72 instead of 0.78 for X_B = 0.5, gamma = 1.2).
      const double lo = started ? x_prev + r_prev + r - overlap(y_prev, 2 * r, r * r_prev / (r + r_prev), gg.e_star)
                                : r - overlap(Hb + r, 2 * r, r, gw.e_star) + offset;
      if (lo > W - r + overlap(y_prev, 2 * r, r, gw.e_star)) break;  // row full: this grain starts the next row
      const double x = lo, y = rest_y(lo, r);
      if (y + r > H || (!by_count && y > Hp)) {  // the hopper is full, or the fill height reached
        full = true;
        break;
      }
      const auto id = std::uint32_t(p.grains.size());
      p.grains.push_back({x, y, 0, 0, 0, r, plan.species[next]});
      cols.add(x, id);
      (plan.species[next] ? p.n_big : p.n_small)++;
      started = true, x_prev = x, y_prev = y, r_prev = r;
      ++next;
    }
  }
  p.dropped = by_count ? std::int64_t(plan.radius.size() - next) : 0;
  finish(s, p);
  return p;
}

}  // namespace

DensePile build_dense_pile(const Scene& s, DenseLayout layout, double load_scale) {
  Rng rng(s.seed);
  const MixturePlan plan = plan_mixture(s, rng);
  if (layout == DenseLayout::deposit) return lay_deposit(s, plan, rng);
  // Twice: touching grains give the top, whose depth sets the overlaps of the second pass.
  const DensePile touching = lay_lattice(s, plan, rng, 0.0, 0.0);
  return lay_lattice(s, plan, rng, touching.top_m, load_scale);
}

std::unique_ptr<DemEngine> make_dense_engine(const Scene& s, const DensePile& pile, int threads, bool outlet_open) {
  auto e = std::make_unique<DemEngine>(s, threads);
  e->add_grains(pile.grains);
  e->set_outlet_open(outlet_open);
  // Sorted along the cell grid, as a running engine is (every neighbor.sort_interval_builds
  // builds) and as LAMMPS sorts its atoms at set-up. (For 9,000 grains the order hardly
  // matters: everything fits in cache.)
  e->rebuild_lists(true);
  return e;
}

}  // namespace hopper::bench
