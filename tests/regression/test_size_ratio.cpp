// Numerical stability at the paper's size ratios gamma = 1.5 and 2 (issue 20 point 5;
// physics.md §4.1): the time step's shortest contact, the neighbour lists'
// completeness with a 2x size spread, the re-entry placement of big grains, the fill, and
// a short end-to-end run, in both engines where an engine is involved.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/material.hpp"
#include "core/rng.hpp"
#include "engine/dem_engine.hpp"
#include "run/mixture.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
// t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5), the textbook Hertz contact time (e = 1).
double analytic_tc(double e_star, double r_eff, double m_eff, double v) {
  return 2.868 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
}

Scene hopper_at(double gamma, std::vector<std::string> more = {}) {
  more.push_back(fmt::format("grains.size_ratio={}", gamma));
  more.push_back("grains.big_mass_fraction=0.5");
  return test::small_hopper(more);
}
}  // namespace

// 1. Time step ---------------------------------------------------------------------------

TEST(SizeRatio, ContactTimeOfEveryPairTypeIsHertz) {
  for (double gamma : {1.0, 1.2, 1.5, 2.0}) {
    for (double e_wall : {1e9, 2e11}) {  // the paper's walls (as the grains) and steel-stiff walls
      Scene s = hopper_at(gamma, {fmt::format("material.wall_youngs_modulus_pa={}", e_wall)});
      const ContactTimes c = contact_times(s);
      const double v = impact_speed(s), rs = 0.5 * s.grains.small_diameter_m, rb = gamma * rs;
      const double ms = disk_mass(s, rs), mb = disk_mass(s, rb);
      const double egg = grain_grain_material(s).e_star, egw = grain_wall_material(s).e_star;
      const double tol = 5e-4;  // 2.868 is rounded
      EXPECT_NEAR(c.small_small_s / analytic_tc(egg, rs / 2, ms / 2, v), 1, tol);
      EXPECT_NEAR(c.small_big_s / analytic_tc(egg, rs * rb / (rs + rb), ms * mb / (ms + mb), v), 1, tol);
      EXPECT_NEAR(c.big_big_s / analytic_tc(egg, rb / 2, mb / 2, v), 1, tol);
      EXPECT_NEAR(c.small_wall_s / analytic_tc(egw, rs, ms, v), 1, tol);
      EXPECT_NEAR(c.big_wall_s / analytic_tc(egw, rb, mb, v), 1, tol);
      // stability() takes the shortest of them all.
      const double all_min = std::min({c.small_small_s, c.small_big_s, c.big_big_s, c.small_wall_s, c.big_wall_s});
      EXPECT_EQ(c.shortest_s, all_min);
      EXPECT_EQ(stability(s).contact_time_s, all_min);
      // Among grain pairs the two small grains are always the shortest; with the paper's
      // walls the small-wall contact is 2^(1/5) longer, with steel walls it is the shortest.
      EXPECT_LE(c.small_small_s, c.small_big_s);
      EXPECT_LE(c.small_big_s, c.big_big_s);
      if (e_wall == 1e9) {
        EXPECT_EQ(c.shortest, "small-small") << gamma;
        EXPECT_NEAR(c.small_wall_s / c.small_small_s, std::pow(2.0, 0.2), 1e-12);
      } else {
        EXPECT_EQ(c.shortest, "small-wall") << gamma;
      }
    }
  }
}

TEST(SizeRatio, SmallSmallIsTheShortestGrainPairForAnyRatioUpTo2) {
  // m*^2 / R* for radii R and gR (m ~ R^2): R^3 g^3 (1 + g) / (1 + g^2)^2 >= 1/2 R^3.
  for (double gamma = 1.0; gamma <= 2.0 + 1e-9; gamma += 0.05) {
    const ContactTimes c = contact_times(hopper_at(gamma));
    EXPECT_LE(c.small_small_s, c.small_big_s * (1 + 1e-12)) << gamma;
    EXPECT_EQ(c.shortest, "small-small") << gamma;
  }
}

TEST(SizeRatio, StiffWallsLowerTheTimeStepLimit) {
  // A wall contact shorter than the grain pair's must lower dt_limit (min_steps_per_contact).
  Scene s = hopper_at(2.0, {"material.youngs_modulus_pa=1e11", "material.wall_youngs_modulus_pa=1e13",
                            "time.min_steps_per_contact=50"});
  const StabilityReport st = stability(s);
  const ContactTimes c = contact_times(s);
  EXPECT_EQ(c.shortest, "small-wall");
  EXPECT_LT(c.small_wall_s, 0.9 * c.small_small_s);  // (2 E*gg^2 / E*gw^2)^(1/5) = 0.87
  EXPECT_DOUBLE_EQ(st.contact_time_s, c.small_wall_s);
  EXPECT_LE(st.dt_limit_s, c.small_wall_s / s.time.min_steps_per_contact * (1 + 1e-12));
  EXPECT_NE(st.limiting.find("small-wall"), std::string::npos) << st.limiting;
}

// 2. Neighbour lists ---------------------------------------------------------------------

namespace {
// Bidisperse disks (d_S = 2 mm, d_B = gamma d_S, half of each), dense or dilute, then `probes` pairs put across cell boundaries at just under the cut-off distance.
std::vector<GrainInit> bidisperse(double gamma, bool dense, std::uint64_t seed, const CellGrid& grid, double skin,
                                  int probes) {
  Rng rng(seed);
  const double ds = 2e-3, db = gamma * ds;
  std::vector<GrainInit> g;
  auto d_of = [&] { return rng.uniform(0, 1) < 0.5 ? ds : db; };
  // Random sequential addition, overlaps up to 0.05 d_S (the scene reader refuses those
  // beyond the blow-up limit): dense (a 40 mm box, 20000 tries: near the random
  // sequential limit) or dilute (300 grains in 120 mm).
  const double box = dense ? 0.02 : 0.06;
  const int tries = dense ? 20000 : 300;
  for (int t = 0; t < tries || (!dense && g.size() < 300); ++t) {
    const double x = rng.uniform(-box, box), y = rng.uniform(-box, box), d = d_of();
    bool ok = true;
    for (const auto& o : g) ok = ok && std::hypot(o.x_m - x, o.y_m - y) > 0.5 * (o.diameter_m + d) - 0.05 * ds;
    if (ok) g.push_back({x, y, 0, 0, 0, d});
    if (!dense && g.size() >= 300) break;
  }
  // Probes: a grain just past a cell edge (x, y or both), its partner one cut-off minus a
  // hair away on the other side, so a grid with cells smaller than d_max + skin misses them.
  for (int k = 0; k < probes; ++k) {
    const double da = k % 2 ? db : ds, dbb = k % 3 ? db : ds;
    const double cut = 0.5 * (da + dbb) + skin;
    const int cx = 20 + 3 * (k % 10), cy = 20 + 3 * (k / 10);
    const double ex = grid.x0 + cx * grid.cell, ey = grid.y0 + cy * grid.cell;
    const double a = std::numbers::pi * (k % 4) / 6;  // 0, 30, 60, 90 degrees
    const double hair = 1e-9, eps = 1e-12 * (k % 5);
    const double x0 = ex + eps, y0 = ey + eps;
    g.push_back({x0, y0, 0, 0, 0, da});
    g.push_back({x0 - (cut - hair) * std::cos(a), y0 - (cut - hair) * std::sin(a), 0, 0, 0, dbb});
  }
  return g;
}
}  // namespace

TEST(SizeRatio, NeighbourListHoldsEveryPairOfBruteForce) {
  for (double gamma : {1.5, 2.0}) {
    for (bool dense : {true, false}) {
      for (std::uint64_t seed : {1, 2, 3}) {
        // The grid a free scene gets: origin at the domain's corner, cell d_max + skin.
        Scene probe = test::free_scene({{0, 0, 0, 0, 0, 2e-3}, {0.01, 0, 0, 0, 0, gamma * 2e-3}});
        const DemEngine pe(probe);
        const std::vector<GrainInit> gi = bidisperse(gamma, dense, seed, pe.grid(), pe.skin(), 40);
        const Scene s = test::free_scene(gi);
        DemEngine e(s);
        ASSERT_DOUBLE_EQ(e.grid().cell, pe.grid().cell);
        ASSERT_DOUBLE_EQ(e.grid().cell, s.max_diameter() + e.skin());
        ASSERT_EQ(e.grid().x0, pe.grid().x0);
        e.rebuild_lists(seed == 2);
        const auto listed = NeighborBuilder::listed_pairs(e.grains(), e.pairs());
        const auto oracle = NeighborBuilder::brute_force_pairs(e.grains(), e.skin());
        EXPECT_EQ(listed, oracle) << "gamma " << gamma << " dense " << dense << " seed " << seed;
        const auto touching = NeighborBuilder::brute_force_pairs(e.grains(), 0.0);
        EXPECT_GT(touching.size(), dense ? 40u : 0u);  // dense: about 75 of about 300 grains
        for (auto p : touching) EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), p));
      }
    }
  }
}

TEST(SizeRatio, HalfSkinRebuildKeepsEveryContactListedAtGamma2) {
  // Big and small grains in fast relative motion; after every step every touching pair
  // is listed (the half-skin rule: two grains each moved < skin/2 approach by < skin).
  Rng rng(7);
  std::vector<GrainInit> g;
  for (int iy = 0; iy < 14; ++iy)
    for (int ix = 0; ix < 14; ++ix) {
      const double d = rng.uniform(0, 1) < 0.5 ? 2e-3 : 4e-3;
      g.push_back({ix * 4.4e-3, iy * 4.4e-3, rng.uniform(-2, 2), rng.uniform(-2, 2), 0, d});
    }
  Scene s = test::free_scene(g);
  s.time.allow_unstable = true;
  s.time.dt_s = 1e-6;
  DemEngine e(s);
  std::size_t checked = 0;
  for (int k = 0; k < 1500; ++k) {
    e.step_once();
    if (k % 3) continue;
    const auto listed = NeighborBuilder::listed_pairs(e.grains(), e.pairs());
    for (auto p : NeighborBuilder::brute_force_pairs(e.grains(), 0.0)) {
      ASSERT_TRUE(std::binary_search(listed.begin(), listed.end(), p)) << "step " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500u);
  EXPECT_GT(e.stats().list_builds, 10u);
}

// 3. Re-entry placement ------------------------------------------------------------------

namespace {
struct ReentryRecord {
  std::uint64_t reentries = 0, big_reentries = 0, first_contacts = 0;
  double max_placement_overlap = 0;  // of a grain just placed, with grains and walls, / d_S
  double max_first_contact = 0;      // overlap / smaller radius, from placement to 2 ms after the first contact
  double max_speed_gain = 0;         // speed in those 2 ms over the speed at the first contact
  double max_speed = 0;              // any grain, m/s
  double max_ke_per_grain = 0;       // units m_S g* d_S
  double max_overlap_any = 0;        // overlap / smaller radius of any pair, every 20th step
};

// Steps the engine one step at a time from the settled pile with the outlet open: a grain
// whose generation grew was placed at the end of that step (both engines recycle there).
ReentryRecord run_recycling(const Scene& s, const std::string& engine, double duration) {
  auto sim = make_engine(s, engine, 1);
  test::load_pile_of(s, *sim);
  sim->set_outlet_open(true);
  const double W = s.hopper.width_m, ds = s.grains.small_diameter_m;
  const double ke_unit = s.small_mass() * s.gravity.effective() * ds;
  ReentryRecord rec;
  Snapshot snap, prev;
  sim->snapshot(prev);
  // Per grain: watched since its re-entry; time since its first contact (< 0: none yet) and
  // its speed then.
  std::vector<std::uint8_t> watched(prev.size(), 0);
  std::vector<double> since(prev.size(), -1), v_contact(prev.size(), 0);
  const double dt = sim->time_step();
  const long steps = std::lround(duration / dt);
  for (long n = 0; n < steps; ++n) {
    sim->advance(dt);
    sim->snapshot(snap);
    for (std::size_t k = 0; k < snap.size(); ++k) {
      if (!snap.active[k]) continue;
      const double speed = std::hypot(snap.vx[k], snap.vy[k]);
      rec.max_speed = std::max(rec.max_speed, speed);
      const bool placed = snap.generation[k] != prev.generation[k];
      if (placed) watched[k] = 1, since[k] = -1, ++rec.reentries, rec.big_reentries += snap.species[k];
      if (!watched[k]) continue;
      double worst = 0, worst_frac = 0;
      for (std::size_t j = 0; j < snap.size(); ++j) {
        if (j == k || !snap.active[j]) continue;
        const double ov = snap.radius[k] + snap.radius[j] - std::hypot(snap.x[k] - snap.x[j], snap.y[k] - snap.y[j]);
        worst = std::max(worst, ov);
        worst_frac = std::max(worst_frac, ov / std::min(snap.radius[k], snap.radius[j]));
      }
      const double wall = std::max(snap.radius[k] - snap.x[k], snap.radius[k] - (W - snap.x[k]));
      worst = std::max(worst, wall), worst_frac = std::max(worst_frac, wall / snap.radius[k]);
      if (placed) rec.max_placement_overlap = std::max(rec.max_placement_overlap, worst / ds);
      rec.max_first_contact = std::max(rec.max_first_contact, worst_frac);
      if (since[k] < 0 && worst > 0) since[k] = 0, v_contact[k] = std::max(speed, 1e-3), ++rec.first_contacts;
      else if (since[k] >= 0) since[k] += dt;
      if (since[k] >= 0) rec.max_speed_gain = std::max(rec.max_speed_gain, speed / v_contact[k]);
      if (since[k] > 2e-3) watched[k] = 0;
    }
    rec.max_ke_per_grain = std::max(rec.max_ke_per_grain, kinetic_energy(snap) / double(snap.size()) / ke_unit);
    if (n % 20 == 0)
      for (std::size_t k = 0; k < snap.size(); ++k)
        for (std::size_t j = k + 1; j < snap.size(); ++j)
          if (snap.active[k] && snap.active[j])
            rec.max_overlap_any = std::max(rec.max_overlap_any, (snap.radius[k] + snap.radius[j] -
                                                                 std::hypot(snap.x[k] - snap.x[j], snap.y[k] - snap.y[j])) /
                                                                    std::min(snap.radius[k], snap.radius[j]));
    std::swap(snap, prev);
  }
  return rec;
}
}  // namespace

TEST(SizeRatio, BigGrainsReenterWithoutOverlapInBothEngines) {
  const Scene s = hopper_at(2.0);
  const double v_bound = impact_speed(s);
  for (const std::string engine : {"dem", "box2d"}) {
    const ReentryRecord r = run_recycling(s, engine, 0.3);
    std::printf("%s gamma 2: %llu re-entries (%llu big), %llu first contacts, placement overlap %.3g d_S, "
                "first-contact overlap %.3g of r, speed gain %.3g, max speed %.3g m/s (bound %.3g), "
                "max KE %.3g m_S g* d_S per grain, any pair's overlap up to %.3g of r\n",
                engine.c_str(), (unsigned long long)r.reentries, (unsigned long long)r.big_reentries,
                (unsigned long long)r.first_contacts, r.max_placement_overlap, r.max_first_contact,
                r.max_speed_gain, r.max_speed, v_bound, r.max_ke_per_grain, r.max_overlap_any);
    EXPECT_GT(r.reentries, 30u) << engine;
    EXPECT_GT(r.big_reentries, 5u) << engine;
    EXPECT_GT(r.first_contacts, 20u) << engine;
    // The placement rule (core/recycle.hpp): gap >= 0 with the grain's own radius and each
    // neighbour's, and inside [r, W - r]; 1e-3 d_S allows Box2D's float positions.
    EXPECT_LT(r.max_placement_overlap, 1e-3) << engine;
    // The first contacts of re-entered grains stay gentle (blow-up is 0.2). Box2D's rigid
    // contacts are resolved by a position solver that leaves deeper overlaps everywhere
    // (measured over 0.3 s: 0.065 of r for re-entered grains and for any pair; DEM 0.009, 0.009).
    EXPECT_LT(r.max_first_contact, engine == "dem" ? 0.05 : 0.15) << engine;
    EXPECT_LT(r.max_first_contact, 1.5 * r.max_overlap_any + 0.01) << engine;  // no worse than the bulk
    EXPECT_LT(r.max_speed_gain, 2.0) << engine;  // a first contact gives no energy
    // Energy bounded: nothing faster than free fall over the hopper height, with margin.
    EXPECT_LT(r.max_speed, 1.5 * v_bound) << engine;
    EXPECT_LT(r.max_ke_per_grain, 20) << engine;
  }
}

// 4. Fill ---------------------------------------------------------------------------------

TEST(SizeRatio, FillReachesItsHeightAndSettlesAtGamma15And2) {
  for (double gamma : {1.5, 2.0}) {
    const Scene s = hopper_at(gamma);
    Rng rng(s.seed);
    const auto plan = plan_mixture(s, rng);
    const auto est = count_poured(plan, std::size_t(plan.estimated_count));
    for (const std::string engine : {"dem", "box2d"}) {
      auto sim = make_engine(s, engine, 1);
      const FillInfo f = test::load_pile_of(s, *sim);
      const double n = double(f.n_small + f.n_big), n_est = double(est.n_small + est.n_big);
      std::printf("%s gamma %.1f: %lld small + %lld big (estimate %lld + %lld), X_B %.3f, top %.2f mm (fill %.1f)\n",
                  engine.c_str(), gamma, (long long)f.n_small, (long long)f.n_big, (long long)est.n_small,
                  (long long)est.n_big, f.mass_fraction_big, f.pile_top_m * 1e3, s.fill.fill_height_m * 1e3);
      EXPECT_TRUE(f.settled) << engine << " " << gamma;
      EXPECT_NEAR(f.mass_fraction_big, 0.5, 0.05) << engine << " " << gamma;
      EXPECT_NEAR(f.pile_top_m, s.fill.fill_height_m, s.big_diameter()) << engine << " " << gamma;
      EXPECT_NEAR(n / n_est, 1.0, 0.2) << engine << " " << gamma;  // `hopper check`'s estimate
      EXPECT_NEAR(est.mass_fraction_big, 0.5, 0.05);
    }
  }
}

// 5. End to end ---------------------------------------------------------------------------

TEST(SizeRatio, EndToEndAtGamma2InBothEngines) {
  const Scene s = hopper_at(2.0, {"run.transient_s=0.05", "run.duration_s=0.2"});
  for (const std::string engine : {"dem", "box2d"}) {
    auto sim = make_engine(s, engine, 1);
    RunOptions opt;
    opt.pile_in = test::pile_for(s, engine);
    opt.write_snapshots = false;
    const RunOutcome r = run_scene(s, *sim, opt);
    const double q = r.results.outlet_flow().mean, phi = r.results.bulk_packing();
    std::printf("%s gamma 2: flow %.1f m_S/s, bulk packing %.4f\n", engine.c_str(), q, phi);
    EXPECT_TRUE(std::isfinite(q)) << engine;
    EXPECT_GT(q, 0) << engine;
    for (double x : test::flow_series(r)) EXPECT_TRUE(std::isfinite(x)) << engine;
    EXPECT_GT(phi, 0.74) << engine;
    EXPECT_LT(phi, 0.9069) << engine;
  }
}
