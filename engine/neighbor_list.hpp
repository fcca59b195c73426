// Cell list + Verlet neighbour list with a skin (physics.md §3-4, issue 4 techniques).
// Pairs i < j within r_i + r_j + skin are listed once; each pair owns its tangential
// spring `xi`, which a rebuild carries over by grain ids (so history survives rebuilds,
// reordering and recycling: a recycled grain's pairs start at zero). A transposed index
// (`gather_*`) lets each grain sum its pair forces in a fixed order, so results are
// bit-identical for any thread count.
#pragma once
#include <cstdint>
#include <type_traits>
#include <vector>

#include "grain_state.hpp"
#include "core/scene.hpp"

namespace hopper {

struct PairList {
  std::vector<std::uint32_t> i, j;   // grain indices, i < j
  std::vector<double> xi;            // tangential spring, m
  std::vector<double> fx, fy, ft;    // force on i (N) and its tangential part, from the last pass
  std::vector<std::uint32_t> gather_start;  // per grain, into gather_entry
  std::vector<std::uint32_t> gather_entry;  // 2 * pair + (grain is the pair's j)
  std::size_t size() const { return i.size(); }
};

struct WallList {  // grain-wall candidates, grouped by grain (CSR)
  std::vector<std::uint32_t> start;  // per grain, into wall / xi
  std::vector<std::uint32_t> wall;
  std::vector<double> xi;
  std::vector<double> fx, fy;        // force on the grain from this wall, for snapshots
};

struct CellGrid {
  double x0 = 0, y0 = 0, cell = 1;
  int nx = 1, ny = 1;
  int cell_of(double x, double y) const;
};

class NeighborBuilder {
 public:
  // Rebuilds both lists for the current positions, carrying the springs over by ids.
  // With `sort`, grains are first reordered along the cell grid (stable counting sort).
  // Inactive grains (recycling queue) are listed nowhere.
  void build(GrainState& g, const std::vector<Segment>& walls, const std::vector<std::uint8_t>& wall_on,
             const CellGrid& grid, double skin, bool sort, PairList& pairs, WallList& wl);
  // All active pairs within r_i + r_j + skin by brute force, as sorted (id_lo << 32 | id_hi).
  static std::vector<std::uint64_t> brute_force_pairs(const GrainState& g, double skin);
  static std::vector<std::uint64_t> listed_pairs(const GrainState& g, const PairList& p);

 private:
  void sort_by_cell(GrainState& g, const CellGrid& grid);
  template <class T>
  std::vector<T>& scratch() {
    if constexpr (std::is_same_v<T, double>) return scratch_d_;
    else if constexpr (std::is_same_v<T, std::uint32_t>) return scratch_u32_;
    else return scratch_u8_;
  }
  std::vector<double> scratch_d_;
  std::vector<std::uint32_t> scratch_u32_;
  std::vector<std::uint8_t> scratch_u8_;
  std::vector<std::uint32_t> cell_start_, cell_items_, cell_of_, order_;
  std::vector<std::pair<std::uint64_t, double>> old_hist_, old_wall_;  // (key, xi), sorted by key
};

}  // namespace hopper
