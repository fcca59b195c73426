// Pile structure (physics.md §6.10): the bond-orientational order psi_6 of each grain and
// the coordination number Z, from the grains' positions and radii alone, so both engines
// are measured by the same rule.
//
// - Neighbours (psi_6): centres closer than kNeighbourFactor x (r_i + r_j). 1.2 lies inside
//   the first minimum of g(r) of dense disk packings (1.3-1.4 contact distances) for
//   mono- and bidisperse piles alike, and keeps a square lattice's diagonals (1.41) out.
//   A tessellation (radical Voronoi) would need no threshold; this rule needs no library
//   and gives 6 neighbours in a hexagonal lattice, 4 in a square one.
// - psi_6,i = (1/n_i) sum_j exp(6 i theta_ij) over the n_i neighbours (0 without any):
//   1 for a grain in a perfect hexagonal environment, 0 in a square one.
// - Contacts (Z): centres closer than (r_i + r_j)(1 + contact_tolerance). The tolerance
//   (default 1 %) admits Box2D's resting contacts, which it keeps at small positive
//   separations (speculative contacts), and DEM overlaps are positive anyway.
// - Rattlers: grains with fewer than 2 contacts among the non-rattlers, removed
//   iteratively (a grain under gravity needs 2 supports at least; walls are not in the
//   snapshot, so grains touching a wall are undercounted: measure away from walls).
#pragma once
#include <complex>
#include <cstdint>
#include <vector>

#include "core/snapshot.hpp"
#include "packing.hpp"

namespace hopper {

inline constexpr double kNeighbourFactor = 1.2;
// A crystalline grain: |psi_6,i| at or above the threshold with at least kCrystallineMinNeighbours
// neighbours (with one neighbour |psi_6,i| = 1 whatever the structure).
inline constexpr double kCrystallineThreshold = 0.7;
inline constexpr int kCrystallineMinNeighbours = 4;
inline constexpr double kStructureContactTolerance = 0.01;     // of r_i + r_j

struct GrainStructure {
  std::vector<std::complex<double>> psi6;  // per grain (snapshot order); 0 for inactive grains
  std::vector<std::uint16_t> neighbours, contacts, contacts_backbone;  // backbone: among non-rattlers
  std::vector<std::uint8_t> rattler;
};

GrainStructure grain_structure(const Snapshot& s, double contact_tolerance = kStructureContactTolerance);

// Means over the active grains whose centres lie in a region.
struct StructureSummary {
  std::size_t grains = 0;
  double psi6_global = NAN;           // |mean psi_6,i|: one orientation across the region
  double psi6_local = NAN;            // mean |psi_6,i|: local order, whatever its orientation
  double crystalline_fraction = NAN;  // share of crystalline grains (above)
  double z = NAN;                     // mean contacts per grain
  double z_no_rattlers = NAN;         // mean contacts among non-rattlers, per non-rattler
  double rattler_fraction = NAN;
};

template <class InRegion>
StructureSummary summarize_structure(const Snapshot& s, const GrainStructure& g, InRegion in_region) {
  StructureSummary out;
  std::complex<double> sum = 0;
  double mag = 0, crystal = 0, z = 0, z_nr = 0, rattlers = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.active[i] || !in_region(s.x[i], s.y[i])) continue;
    ++out.grains;
    sum += g.psi6[i];
    const double a = std::abs(g.psi6[i]);
    mag += a, z += g.contacts[i];
    crystal += a >= kCrystallineThreshold && g.neighbours[i] >= kCrystallineMinNeighbours;
    if (g.rattler[i]) ++rattlers;
    else z_nr += g.contacts_backbone[i];
  }
  if (!out.grains) return out;
  const double n = double(out.grains);
  out.psi6_global = std::abs(sum) / n, out.psi6_local = mag / n, out.crystalline_fraction = crystal / n;
  out.z = z / n, out.rattler_fraction = rattlers / n;
  out.z_no_rattlers = rattlers < n ? z_nr / (n - rattlers) : NAN;
  return out;
}

inline StructureSummary summarize_structure(const Snapshot& s, const GrainStructure& g, const Rect& r) {
  return summarize_structure(s, g, [&](double x, double y) { return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1; });
}

}  // namespace hopper
