#include "structure.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hopper {

GrainStructure grain_structure(const Snapshot& s, double contact_tolerance) {
  const std::size_t n = s.size();
  GrainStructure g;
  g.psi6.assign(n, 0.0);
  g.neighbours.assign(n, 0), g.contacts.assign(n, 0), g.contacts_backbone.assign(n, 0), g.rattler.assign(n, 0);
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY, r_max = 0;
  std::size_t active = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.active[i]) continue;
    ++active;
    x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    r_max = std::max(r_max, s.radius[i]);
  }
  if (active < 2 || !(r_max > 0)) return g;
  // Cells of at least the largest neighbour distance, so that neighbours sit in adjacent
  // cells; coarser where the grains are spread out, so that the grid stays O(N).
  const double reach = kNeighbourFactor * 2 * r_max;
  double cell = reach;
  const double limit = 4.0 * double(active) + 16;
  while ((std::floor((x1 - x0) / cell) + 1) * (std::floor((y1 - y0) / cell) + 1) > limit) cell *= 2;
  const auto nx = std::size_t(std::floor((x1 - x0) / cell)) + 1, ny = std::size_t(std::floor((y1 - y0) / cell)) + 1;
  std::vector<std::uint32_t> head(nx * ny, UINT32_MAX), next(n, UINT32_MAX);
  auto cell_of = [&](std::size_t i) {
    const auto cx = std::min(nx - 1, std::size_t((s.x[i] - x0) / cell));
    const auto cy = std::min(ny - 1, std::size_t((s.y[i] - y0) / cell));
    return cy * nx + cx;
  };
  for (std::size_t i = n; i-- > 0;)  // reverse, so that each cell's chain is in id order
    if (s.active[i]) {
      const auto c = cell_of(i);
      next[i] = head[c], head[c] = std::uint32_t(i);
    }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> touching;
  auto pair = [&](std::uint32_t i, std::uint32_t j) {
    const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i], d2 = dx * dx + dy * dy, rr = s.radius[i] + s.radius[j];
    if (!(d2 < kNeighbourFactor * kNeighbourFactor * rr * rr) || d2 <= 0) return;
    const double d = std::sqrt(d2);
    const std::complex<double> u(dx / d, dy / d), u2 = u * u, u6 = u2 * u2 * u2;  // exp(6 i theta)
    g.psi6[i] += u6, g.psi6[j] += u6;  // theta_ji = theta_ij + pi: the same sixth power
    ++g.neighbours[i], ++g.neighbours[j];
    if (d < rr * (1 + contact_tolerance)) touching.emplace_back(i, j), ++g.contacts[i], ++g.contacts[j];
  };
  for (std::size_t cy = 0; cy < ny; ++cy)
    for (std::size_t cx = 0; cx < nx; ++cx)
      for (std::uint32_t i = head[cy * nx + cx]; i != UINT32_MAX; i = next[i]) {
        for (std::uint32_t j = next[i]; j != UINT32_MAX; j = next[j]) pair(i, j);  // same cell
        // Half of the 8 neighbouring cells (E, NW, N, NE), so that each pair is met once.
        const std::pair<int, int> half[] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
        for (const auto& [ox, oy] : half) {
          const long qx = long(cx) + ox, qy = long(cy) + oy;
          if (qx < 0 || qy < 0 || qx >= long(nx) || qy >= long(ny)) continue;
          for (std::uint32_t j = head[std::size_t(qy) * nx + std::size_t(qx)]; j != UINT32_MAX; j = next[j]) pair(i, j);
        }
      }
  for (std::size_t i = 0; i < n; ++i)
    if (g.neighbours[i]) g.psi6[i] /= double(g.neighbours[i]);
  // Rattlers: peel off grains with fewer than 2 contacts among the rest, until none is left.
  std::vector<std::vector<std::uint32_t>> adj(n);
  for (const auto& [i, j] : touching) adj[i].push_back(j), adj[j].push_back(i);
  g.contacts_backbone = g.contacts;
  std::vector<std::uint32_t> peel;
  for (std::size_t i = 0; i < n; ++i)
    if (s.active[i] && g.contacts_backbone[i] < 2) g.rattler[i] = 1, peel.push_back(std::uint32_t(i));
  while (!peel.empty()) {
    const std::uint32_t i = peel.back();
    peel.pop_back();
    for (std::uint32_t j : adj[i]) {
      if (g.rattler[j]) continue;
      if (--g.contacts_backbone[j] < 2) g.rattler[j] = 1, peel.push_back(j);
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (g.rattler[i]) g.contacts_backbone[i] = 0;
  return g;
}

}  // namespace hopper
