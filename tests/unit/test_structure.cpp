// Pile structure (measure/structure.hpp): psi_6 and Z on lattices with known answers, a
// Poisson set, rattlers, and the cell search against a brute-force O(N^2) oracle; the CSV of
// `hopper export structure` (interop/structure_export.hpp) on the same lattices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/rng.hpp"
#include "interop/structure_export.hpp"
#include "measure/structure.hpp"
#include "tests/temp_dir.hpp"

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

namespace {
// The CSV's rows as columns by name, and its "# key = value" lines.
struct Csv {
  std::map<std::string, std::vector<double>> col;
  std::map<std::string, std::string> meta;
};
Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> names;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      if (const auto eq = line.find(" = "); eq != std::string::npos)
        c.meta[line.substr(2, eq - 2)] = line.substr(eq + 3);
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (names.empty()) {
      names = cells;
      continue;
    }
    EXPECT_EQ(cells.size(), names.size()) << line;
    for (std::size_t k = 0; k < names.size() && k < cells.size(); ++k) c.col[names[k]].push_back(std::stod(cells[k]));
  }
  return c;
}
Csv csv_of(const Snapshot& s, const test::TempDir& t) {
  const std::string path = (t.path / "pile_structure.csv").string();
  write_structure_csv(path, s, grain_structure(s), kInner, {{"scene", "test"}});
  return read_csv(path);
}
}  // namespace

TEST(StructureCsv, HexagonalPatchIsOneInsideAndItsSummaryIsTheObserversRule) {
  test::TempDir t;
  Snapshot s = grains(hexagonal(20, 20), 0.5);
  s.active[0] = 0;  // an inactive grain has no row
  const Csv c = csv_of(s, t);
  ASSERT_EQ(c.col.at("id").size(), s.size() - 1);
  std::size_t inner = 0;
  for (std::size_t k = 0; k < c.col.at("id").size(); ++k) {
    const double x = c.col.at("x_m")[k], y = c.col.at("y_m")[k];
    EXPECT_DOUBLE_EQ(c.col.at("radius_m")[k], 0.5);
    const bool in = x >= kInner.x0 && x < kInner.x1 && y >= kInner.y0 && y < kInner.y1;
    EXPECT_EQ(c.col.at("in_bulk")[k], in ? 1 : 0);
    if (!in) continue;
    ++inner;
    EXPECT_NEAR(c.col.at("psi6_abs")[k], 1.0, 1e-8);
    EXPECT_EQ(c.col.at("neighbours")[k], 6);
    EXPECT_EQ(c.col.at("crystalline")[k], 1);
  }
  EXPECT_GT(inner, 80u);
  // The corner grain (19, 0): its 3 bonds lie on the lattice too (|psi_6| = 1), but 3
  // neighbours are too few for a crystalline grain.
  const auto& ids = c.col.at("id");
  const std::size_t corner = std::size_t(std::find(ids.begin(), ids.end(), 19.0) - ids.begin());
  EXPECT_NEAR(c.col.at("psi6_abs")[corner], 1.0, 1e-8);
  EXPECT_EQ(c.col.at("neighbours")[corner], 3);
  EXPECT_EQ(c.col.at("crystalline")[corner], 0);
  const StructureSummary m = summarize_structure(s, grain_structure(s), kInner);
  EXPECT_EQ(std::stod(c.meta.at("pile_psi6_local")), m.psi6_local);
  EXPECT_EQ(std::stod(c.meta.at("pile_psi6_global")), m.psi6_global);
  EXPECT_EQ(std::stod(c.meta.at("pile_crystalline_fraction")), m.crystalline_fraction);
  EXPECT_EQ(std::stoul(c.meta.at("pile_grains")), inner);
}

TEST(StructureCsv, SquarePatchIsZeroInside) {
  test::TempDir t;
  std::vector<std::pair<double, double>> p;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) p.emplace_back(i, j);
  const Csv c = csv_of(grains(p, 0.5), t);
  std::size_t inner = 0;
  for (std::size_t k = 0; k < c.col.at("id").size(); ++k) {
    if (!c.col.at("in_bulk")[k]) continue;
    ++inner;
    EXPECT_NEAR(c.col.at("psi6_abs")[k], 0.0, 1e-8);
    EXPECT_EQ(c.col.at("neighbours")[k], 4);
    EXPECT_EQ(c.col.at("crystalline")[k], 0);
  }
  EXPECT_GT(inner, 80u);
  EXPECT_NEAR(std::stod(c.meta.at("pile_psi6_local")), 0.0, 1e-12);
}
