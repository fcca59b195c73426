// Pile structure (measure/structure.hpp): psi_6 and Z on lattices with known answers, a
// Poisson set, rattlers, and the cell search against a brute-force O(N^2) oracle.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "measure/structure.hpp"

using namespace hopper;

namespace {
Snapshot grains(const std::vector<std::pair<double, double>>& p, double r) {
  Snapshot s;
  s.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    s.id[i] = std::uint32_t(i), s.x[i] = p[i].first, s.y[i] = p[i].second, s.radius[i] = r, s.active[i] = 1;
  return s;
}
// Rows of touching disks (diameter 1), the odd rows shifted by 1/2 and sqrt(3)/2 apart.
std::vector<std::pair<double, double>> hexagonal(int nx, int ny) {
  std::vector<std::pair<double, double>> p;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) p.emplace_back(i + 0.5 * (j % 2), j * std::sqrt(3.0) / 2);
  return p;
}
const Rect kInner{4.5, 4, 15.5, 13};  // away from the lattices' edges
}  // namespace

TEST(Structure, HexagonalLatticeIsPerfectlyOrderedWithSixContacts) {
  const Snapshot s = grains(hexagonal(20, 20), 0.5);
  const GrainStructure g = grain_structure(s);
  const StructureSummary m = summarize_structure(s, g, kInner);
  ASSERT_GT(m.grains, 80u);
  EXPECT_NEAR(m.psi6_global, 1.0, 1e-12);
  EXPECT_NEAR(m.psi6_local, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.crystalline_fraction, 1.0);
  EXPECT_DOUBLE_EQ(m.z, 6.0);
  EXPECT_DOUBLE_EQ(m.z_no_rattlers, 6.0);
  EXPECT_DOUBLE_EQ(m.rattler_fraction, 0.0);
  // Rotating the lattice by 10 degrees keeps |psi_6| (it turns the phase, not the order).
  Snapshot r = s;
  const double c = std::cos(0.1745), sn = std::sin(0.1745);
  for (std::size_t i = 0; i < r.size(); ++i) r.x[i] = c * s.x[i] - sn * s.y[i], r.y[i] = sn * s.x[i] + c * s.y[i];
  const GrainStructure gr = grain_structure(r);
  std::size_t i = 10 * 20 + 10;  // an inner grain
  EXPECT_NEAR(std::abs(gr.psi6[i]), 1.0, 1e-12);
  EXPECT_NEAR(std::arg(gr.psi6[i]), std::remainder(6 * 0.1745, 2 * M_PI), 1e-9);
}

TEST(Structure, SquareLatticeHasNoHexaticOrderAndFourContacts) {
  std::vector<std::pair<double, double>> p;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) p.emplace_back(i, j);
  const Snapshot s = grains(p, 0.5);
  const StructureSummary m = summarize_structure(s, grain_structure(s), kInner);
  EXPECT_NEAR(m.psi6_local, 0.0, 1e-12);  // exp(6 i k pi/2) over k = 0..3 sums to 0
  EXPECT_NEAR(m.psi6_global, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.crystalline_fraction, 0.0);
  EXPECT_DOUBLE_EQ(m.z, 4.0);
}

TEST(Structure, PoissonPointsHaveNoGlobalOrder) {
  Rng rng(11);
  std::vector<std::pair<double, double>> p;
  for (int i = 0; i < 4000; ++i) p.emplace_back(rng.uniform(0, 60), rng.uniform(0, 60));
  const Snapshot s = grains(p, 0.5);  // overlapping freely: positions only
  const StructureSummary m = summarize_structure(s, grain_structure(s), Rect{0, 0, 60, 60});
  // Random phases: |mean psi_6| ~ sqrt(<|psi_6,i|^2> / N), about 0.01 here.
  EXPECT_LT(m.psi6_global, 0.05);
  EXPECT_LT(m.crystalline_fraction, 0.1);  // by chance about 6 % (4+ random neighbours in line)
}

TEST(Structure, RattlersArePeeledIteratively) {
  // A chain of 4 touching disks on a line: both ends have one contact, then the inner two
  // are left with one each: all four are rattlers. A closed triangle has none.
  Snapshot chain = grains({{0, 0}, {1, 0}, {2, 0}, {3, 0}}, 0.5);
  const GrainStructure g = grain_structure(chain);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(g.rattler[i], 1) << i;
  Snapshot tri = grains({{0, 0}, {1, 0}, {0.5, std::sqrt(3.0) / 2}, {5, 5}}, 0.5);  // + a loose grain
  const GrainStructure t = grain_structure(tri);
  EXPECT_EQ(t.rattler[0] + t.rattler[1] + t.rattler[2], 0);
  EXPECT_EQ(t.rattler[3], 1);
  const StructureSummary m = summarize_structure(tri, t, Rect{-1, -1, 6, 6});
  EXPECT_DOUBLE_EQ(m.z, 6.0 / 4);
  EXPECT_DOUBLE_EQ(m.z_no_rattlers, 2.0);
  EXPECT_DOUBLE_EQ(m.rattler_fraction, 0.25);
}

TEST(Structure, ContactToleranceAndInactiveGrains) {
  Snapshot s = grains({{0, 0}, {1.005, 0}, {2.02, 0}}, 0.5);  // gaps 0.5 % and 1.5 % of r_i + r_j
  GrainStructure g = grain_structure(s);
  EXPECT_EQ(g.contacts[0], 1);
  EXPECT_EQ(g.contacts[1], 1);  // the 1.5 % gap is no contact
  EXPECT_EQ(g.neighbours[1], 2);
  s.active[0] = 0;  // waiting in the recycling queue: not there
  g = grain_structure(s);
  EXPECT_EQ(g.neighbours[1], 1);
  EXPECT_EQ(g.contacts[1], 0);
}

TEST(Structure, CellSearchMatchesBruteForceOnABidisperseSet) {
  Rng rng(5);
  Snapshot s;
  s.resize(1500);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.id[i] = std::uint32_t(i), s.active[i] = i % 17 != 0;
    s.radius[i] = i % 3 ? 0.5 : 0.75;
    s.x[i] = rng.uniform(0, 40), s.y[i] = rng.uniform(0, 80);
  }
  s.x[7] = 1e3;  // one far grain: the grid coarsens rather than growing to millions of cells
  const GrainStructure g = grain_structure(s);
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::complex<double> psi = 0;
    int n = 0, c = 0;
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (j == i || !s.active[i] || !s.active[j]) continue;
      const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i], d = std::hypot(dx, dy), rr = s.radius[i] + s.radius[j];
      if (d >= kNeighbourFactor * rr) continue;
      ++n, psi += std::polar(1.0, 6 * std::atan2(dy, dx));
      c += d < rr * (1 + kStructureContactTolerance);
    }
    ASSERT_EQ(g.neighbours[i], n) << i;
    ASSERT_EQ(g.contacts[i], c) << i;
    if (n) {
      ASSERT_LT(std::abs(g.psi6[i] - psi / double(n)), 1e-12) << i;
    }
  }
}
