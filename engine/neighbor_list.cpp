#include "neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "core/segment_geometry.hpp"

namespace hopper {
namespace {
inline std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
  return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
}
inline std::uint64_t wall_key(std::uint32_t id, std::uint32_t wall) { return (std::uint64_t(id) << 32) | wall; }

double lookup(const std::vector<std::pair<std::uint64_t, double>>& h, std::uint64_t key) {
  auto it = std::lower_bound(h.begin(), h.end(), key, [](const auto& e, std::uint64_t k) { return e.first < k; });
  return it != h.end() && it->first == key ? it->second : 0.0;
}
}  // namespace

int CellGrid::cell_of(double x, double y) const {
  // Grains outside the grid (falling below the hopper, bouncing over it) share the edge cells.
  const double fx = std::clamp((x - x0) / cell, 0.0, double(nx - 1));
  const double fy = std::clamp((y - y0) / cell, 0.0, double(ny - 1));
  return int(fy) * nx + int(fx);
}

void NeighborBuilder::sort_by_cell(GrainState& g, const CellGrid& grid) {
  const std::size_t n = g.size();
  const std::size_t ncell = std::size_t(grid.nx) * grid.ny;
  cell_start_.assign(ncell + 2, 0);
  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    cell_of_[k] = g.active[k] ? grid.cell_of(g.x[k], g.y[k]) : std::uint32_t(ncell);  // parked grains last
    ++cell_start_[cell_of_[k] + 1];
  }
  for (std::size_t c = 0; c + 1 < cell_start_.size(); ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);
  for (std::size_t k = 0; k < n; ++k) order_[cell_start_[cell_of_[k]]++] = std::uint32_t(k);
  g.for_each_array([&](auto& v) {
    // Scratch of the array's own type, kept between sorts: no allocation once warm.
    auto& tmp = scratch<typename std::decay_t<decltype(v)>::value_type>();
    tmp.assign(v.begin(), v.end());
    for (std::size_t k = 0; k < n; ++k) v[k] = tmp[order_[k]];
  });
}

void NeighborBuilder::build(GrainState& g, const std::vector<Segment>& walls, const std::vector<std::uint8_t>& wall_on,
                            const CellGrid& grid, double skin, bool sort, PairList& p, WallList& wl) {
  const std::size_t n = g.size();
  // 1. The springs of the old lists, keyed by ids (the old lists index the current order).
  old_hist_.clear();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::uint32_t a = p.i[k], b = p.j[k];
    if (p.xi[k] != 0.0 && !g.fresh[a] && !g.fresh[b]) old_hist_.push_back({pair_key(g.id[a], g.id[b]), p.xi[k]});
  }
  std::sort(old_hist_.begin(), old_hist_.end());
  old_wall_.clear();
  for (std::size_t k = 0; k + 1 < wl.start.size() && k < n; ++k)
    for (std::uint32_t e = wl.start[k]; e < wl.start[k + 1]; ++e)
      if (wl.xi[e] != 0.0 && !g.fresh[k]) old_wall_.push_back({wall_key(g.id[k], wl.wall[e]), wl.xi[e]});
  std::sort(old_wall_.begin(), old_wall_.end());

  if (sort) sort_by_cell(g, grid);

  // 2. Bin active grains into cells.
  const std::size_t ncell = std::size_t(grid.nx) * grid.ny;
  cell_start_.assign(ncell + 1, 0);
  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!g.active[k]) continue;
    cell_of_[k] = std::uint32_t(grid.cell_of(g.x[k], g.y[k]));
    ++cell_start_[cell_of_[k] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(cell_start_[ncell]);
  {
    order_.assign(cell_start_.begin(), cell_start_.end() - 1);  // fill cursor per cell
    for (std::size_t k = 0; k < n; ++k)
      if (g.active[k]) cell_items_[order_[cell_of_[k]]++] = std::uint32_t(k);
  }

  // 3. Pairs i < j within r_i + r_j + skin, in order of i (then cell, then j).
  // Capacities keep 50 % headroom over the last count, so a warm run does not allocate.
  const std::size_t want = p.i.size() + p.i.size() / 2 + 64;
  for (auto* v : {&p.i, &p.j}) v->clear(), v->reserve(want);
  p.xi.clear(), p.xi.reserve(want);
  for (auto* v : {&p.fx, &p.fy, &p.ft}) v->reserve(want);
  p.gather_entry.reserve(2 * want);
  old_hist_.reserve(want);
  for (std::size_t a = 0; a < n; ++a) {
    if (!g.active[a]) continue;
    const int c = int(cell_of_[a]), cx = c % grid.nx, cy = c / grid.nx;
    for (int oy = -1; oy <= 1; ++oy) {
      const int yy = cy + oy;
      if (yy < 0 || yy >= grid.ny) continue;
      for (int ox = -1; ox <= 1; ++ox) {
        const int xx = cx + ox;
        if (xx < 0 || xx >= grid.nx) continue;
        const int cc = yy * grid.nx + xx;
        for (std::uint32_t e = cell_start_[cc]; e < cell_start_[cc + 1]; ++e) {
          const std::uint32_t b = cell_items_[e];
          if (b <= a) continue;
          const double dx = g.x[a] - g.x[b], dy = g.y[a] - g.y[b], rc = g.radius[a] + g.radius[b] + skin;
          if (dx * dx + dy * dy < rc * rc) {
            p.i.push_back(std::uint32_t(a));
            p.j.push_back(b);
            p.xi.push_back(old_hist_.empty() ? 0.0 : lookup(old_hist_, pair_key(g.id[a], g.id[b])));
          }
        }
      }
    }
  }
  const std::size_t np = p.size();
  p.fx.assign(np, 0.0), p.fy.assign(np, 0.0), p.ft.assign(np, 0.0);

  // 4. Transposed index: each grain's pairs, as i first then as j, each in pair order.
  p.gather_start.assign(n + 1, 0);
  for (std::size_t k = 0; k < np; ++k) ++p.gather_start[p.i[k] + 1], ++p.gather_start[p.j[k] + 1];
  for (std::size_t k = 0; k < n; ++k) p.gather_start[k + 1] += p.gather_start[k];
  p.gather_entry.resize(2 * np);
  order_.assign(p.gather_start.begin(), p.gather_start.end() - 1);
  for (std::size_t k = 0; k < np; ++k) p.gather_entry[order_[p.i[k]]++] = std::uint32_t(2 * k);
  for (std::size_t k = 0; k < np; ++k) p.gather_entry[order_[p.j[k]]++] = std::uint32_t(2 * k + 1);

  // 5. Wall candidates per grain.
  wl.start.assign(n + 1, 0);
  const std::size_t wwant = wl.wall.size() + wl.wall.size() / 2 + 64;
  wl.wall.clear(), wl.xi.clear();
  wl.wall.reserve(wwant), wl.xi.reserve(wwant), wl.fx.reserve(wwant), wl.fy.reserve(wwant);
  old_wall_.reserve(wwant);
  for (std::size_t a = 0; a < n; ++a) {
    if (g.active[a]) {
      for (std::uint32_t w = 0; w < walls.size(); ++w) {
        if (!wall_on[w]) continue;
        const auto q = closest_point(walls[w], g.x[a], g.y[a]);
        const double dx = g.x[a] - q.x, dy = g.y[a] - q.y, rc = g.radius[a] + skin;
        if (dx * dx + dy * dy < rc * rc) {
          wl.wall.push_back(w);
          wl.xi.push_back(old_wall_.empty() ? 0.0 : lookup(old_wall_, wall_key(g.id[a], w)));
        }
      }
    }
    wl.start[a + 1] = std::uint32_t(wl.wall.size());
  }
  wl.fx.assign(wl.wall.size(), 0.0), wl.fy.assign(wl.wall.size(), 0.0);

  // 6. Reference positions for the displacement criterion.
  for (std::size_t k = 0; k < n; ++k) g.x_built[k] = g.x[k], g.y_built[k] = g.y[k], g.fresh[k] = 0;
}

std::vector<std::uint64_t> NeighborBuilder::brute_force_pairs(const GrainState& g, double skin) {
  std::vector<std::uint64_t> out;
  for (std::size_t a = 0; a < g.size(); ++a)
    for (std::size_t b = a + 1; b < g.size(); ++b) {
      if (!g.active[a] || !g.active[b]) continue;
      const double dx = g.x[a] - g.x[b], dy = g.y[a] - g.y[b], rc = g.radius[a] + g.radius[b] + skin;
      if (dx * dx + dy * dy < rc * rc) out.push_back(pair_key(g.id[a], g.id[b]));
    }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint64_t> NeighborBuilder::listed_pairs(const GrainState& g, const PairList& p) {
  std::vector<std::uint64_t> out;
  for (std::size_t k = 0; k < p.size(); ++k) out.push_back(pair_key(g.id[p.i[k]], g.id[p.j[k]]));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace hopper
