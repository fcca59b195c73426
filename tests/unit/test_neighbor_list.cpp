// The cell list against brute force, and tangential history across rebuilds and reordering.
#include <gtest/gtest.h>

#include "engine/dem_engine.hpp"
#include "core/rng.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
std::vector<GrainInit> random_grains(int n, double box, std::uint64_t seed, double dmin = 1.5e-3, double dmax = 3e-3) {
  Rng rng(seed);
  std::vector<GrainInit> g;
  while (int(g.size()) < n) {
    const double d = rng.uniform(dmin, dmax), x = rng.uniform(-box, box), y = rng.uniform(-box, box);
    bool ok = true;
    for (const auto& o : g) ok = ok && std::hypot(o.x_m - x, o.y_m - y) > 0.5 * (o.diameter_m + d) * 0.95;
    if (ok) g.push_back({x, y, rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0, d});
  }
  return g;
}
}  // namespace

TEST(NeighborList, CellListPairsEqualBruteForce) {
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    Scene s = test::free_scene(random_grains(400, 0.03, seed));
    DemEngine e(s);
    e.rebuild_lists(seed % 2 == 0);  // with and without the spatial sort
    double dmin = 1;
    for (const auto& g : s.grains_init) dmin = std::min(dmin, g.diameter_m);
    const double skin = s.neighbor.skin_fraction * dmin;  // the engine's skin for free scenes
    EXPECT_EQ(NeighborBuilder::listed_pairs(e.grains(), e.pairs()), NeighborBuilder::brute_force_pairs(e.grains(), skin))
        << "seed " << seed;
  }
}

TEST(NeighborList, ListsStayCompleteWhileGrainsMove) {
  // After many steps and automatic rebuilds every touching pair is still listed.
  Scene s = test::free_scene(random_grains(300, 0.02, 9));
  for (auto& g : s.grains_init) g.vx_m_s *= 5, g.vy_m_s *= 5;
  DemEngine e(s);
  e.advance(0.01);
  const auto listed = NeighborBuilder::listed_pairs(e.grains(), e.pairs());
  const auto touching = NeighborBuilder::brute_force_pairs(e.grains(), 0.0);
  for (auto p : touching) EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), p));
  EXPECT_GT(e.stats().list_builds, 1u);
}

TEST(NeighborList, HistorySurvivesRebuildAndReordering) {
  // Two grains pressed together and sheared; other grains far away so a sort reorders them.
  std::vector<GrainInit> g = {{0.01, 0.0, 0, 0, 0, 2e-3}, {0.01, 1.99e-3, 0.05, 0, 0, 2e-3}};
  for (int k = 0; k < 20; ++k) g.push_back({-0.02 + 0.003 * k, -0.02, 0, 0, 0, 2e-3});
  Scene s = test::free_scene(g);
  s.material.friction = 10;  // stick
  DemEngine e(s);
  e.rebuild_lists(false);
  e.compute_forces();
  for (int k = 0; k < 10; ++k) e.step_once();  // still touching (they repel apart within ~50 us)
  auto spring = [&] {
    const auto& p = e.pairs();
    const auto& gs = e.grains();
    for (std::size_t k = 0; k < p.size(); ++k) {
      const auto a = gs.id[p.i[k]], b = gs.id[p.j[k]];
      if ((a == 0 && b == 1) || (a == 1 && b == 0)) return (a == 0 ? 1.0 : -1.0) * p.xi[k];
    }
    return 0.0;
  };
  const double before = spring();
  ASSERT_NE(before, 0.0);
  e.rebuild_lists(true);  // sorted: grain order changes
  EXPECT_NE(e.grains().id[0], 0u);
  EXPECT_DOUBLE_EQ(spring(), before);
  e.rebuild_lists(false);
  EXPECT_DOUBLE_EQ(spring(), before);
}
