#include "dem_state_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/blow_up_limits.hpp"
#include "core/material.hpp"

namespace hopper {
namespace {

[[noreturn]] void corrupt(const std::string& what) { throw std::runtime_error("state file is corrupt: " + what); }

template <class T>
void require_finite(const std::vector<T>& v, const char* name) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k])) corrupt(fmt::format("{}[{}] is not finite", name, k));
}

void require_flag(const std::vector<std::uint8_t>& v, const char* name) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (v[k] > 1) corrupt(fmt::format("{}[{}] = {} (expected 0 or 1)", name, k, v[k]));
}

// A CSR index over `rows` rows into `entries` entries: starts at 0, never decreases, ends at `entries`.
void require_csr(const std::vector<std::uint32_t>& start, std::size_t rows, std::size_t entries, const char* name) {
  if (start.size() != rows + 1) corrupt(fmt::format("{} has {} entries, expected {}", name, start.size(), rows + 1));
  if (start[0] != 0) corrupt(fmt::format("{}[0] = {} (expected 0)", name, start[0]));
  for (std::size_t k = 0; k < rows; ++k)
    if (start[k + 1] < start[k]) corrupt(fmt::format("{} decreases at {}", name, k));
  if (start[rows] != entries) corrupt(fmt::format("{} ends at {}, the list has {}", name, start[rows], entries));
}

// Relative agreement for quantities the engine derives from the radius (1/m, 1/I).
bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); }

}  // namespace

DiameterRange scene_diameter_range(const Scene& s) {
  if (s.kind == SceneKind::free && !s.grains_init.empty()) {
    DiameterRange r{1e300, 0};
    for (const auto& gi : s.grains_init) r.min_m = std::min(r.min_m, gi.diameter_m), r.max_m = std::max(r.max_m, gi.diameter_m);
    return r;
  }
  return {s.grains.small_diameter_m * (1.0 - s.grains.polydispersity), s.max_diameter()};
}

double max_active_overlap_fraction(const GrainState& g) {
  std::vector<std::uint32_t> order;
  double r_max = 0;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.active[k]) order.push_back(std::uint32_t(k)), r_max = std::max(r_max, g.radius[k]);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return g.x[a] < g.x[b]; });
  double worst = 0;
  for (std::size_t p = 0; p < order.size(); ++p) {
    const std::uint32_t a = order[p];
    // Any grain touching a lies within r_a + r_max along x: later grains beyond that cannot.
    for (std::size_t q = p + 1; q < order.size() && g.x[order[q]] - g.x[a] < g.radius[a] + r_max; ++q) {
      const std::uint32_t b = order[q];
      const double dx = g.x[a] - g.x[b], dy = g.y[a] - g.y[b], rs = g.radius[a] + g.radius[b];
      if (std::abs(dy) >= rs) continue;
      const double d2 = dx * dx + dy * dy;
      if (d2 >= rs * rs) continue;
      worst = std::max(worst, (rs - std::sqrt(d2)) / std::min(g.radius[a], g.radius[b]));
    }
  }
  return worst;
}

void check_dem_state(const Scene& scene, const GrainState& g, const PairList& p, const WallList& wl,
                     std::size_t wall_count, const std::vector<std::uint32_t>& queue, const DemStateCounters& c) {
  const std::size_t n = g.size();
  if (n >= (std::size_t(1) << 32)) corrupt(fmt::format("{} grains (ids are 32-bit)", n));
  g.for_each_array([&](const auto& v) {
    if (v.size() != n) corrupt(fmt::format("a grain array has {} entries, the grain count is {}", v.size(), n));
  });

  // Ids: a permutation of 0..n-1 (they index id-ordered arrays: snapshots, the id map).
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t id = g.id[k];
    if (id >= n) corrupt(fmt::format("grain id {} at index {} is out of range (grain count {})", id, k, n));
    if (seen[id]) corrupt(fmt::format("grain id {} appears twice", id));
    seen[id] = 1;
  }

  // Finite values: a NaN position would be binned into an undefined cell.
  require_finite(g.x, "x"), require_finite(g.y, "y"), require_finite(g.vx, "vx"), require_finite(g.vy, "vy");
  require_finite(g.omega, "omega"), require_finite(g.fx, "fx"), require_finite(g.fy, "fy");
  require_finite(g.torque, "torque"), require_finite(g.x_built, "x_built"), require_finite(g.y_built, "y_built");
  require_flag(g.species, "species"), require_flag(g.active, "active"), require_flag(g.fresh, "fresh");

  // Radii within the scene's range; masses and inertias as the engine derives them (add_grains).
  const DiameterRange dr = scene_diameter_range(scene);
  const double r_lo = 0.5 * dr.min_m * (1 - 1e-9), r_hi = 0.5 * dr.max_m * (1 + 1e-9);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = g.radius[k];
    if (!(r > 0 && r >= r_lo && r <= r_hi))
      corrupt(fmt::format("grain {} has radius {:.6g} m, outside the scene's [{:.6g}, {:.6g}] m", g.id[k], r,
                          0.5 * dr.min_m, 0.5 * dr.max_m));
    const double m = disk_mass(scene, r);
    if (!close(g.inv_mass[k], 1.0 / m) || !close(g.inv_inertia[k], 2.0 / (m * r * r)))
      corrupt(fmt::format("grain {}: inverse mass or inertia does not match its radius", g.id[k]));
  }
  // Speeds, and what one step's kick adds, within the engine's runaway limit: a finite but
  // absurd value would overflow to inf within a step, between two blow-up checks.
  const BlowUpLimits limits = blow_up_limits(scene);  // the engine's own (core/blow_up_limits.hpp)
  const double v_max = limits.max_speed_m_s;
  const double dt = scene.time.dt_s;
  for (std::size_t k = 0; k < n; ++k) {
    if (!g.active[k]) continue;
    const double r = g.radius[k];
    if (!(std::hypot(g.vx[k], g.vy[k]) <= v_max && std::abs(g.omega[k]) * r <= v_max))
      corrupt(fmt::format("grain {} moves faster than the runaway limit {:.3g} m/s", g.id[k], v_max));
    if (!(std::hypot(g.fx[k], g.fy[k]) * g.inv_mass[k] * dt <= v_max && std::abs(g.torque[k]) * g.inv_inertia[k] * r * dt <= v_max))
      corrupt(fmt::format("grain {}: force or torque would exceed the runaway speed in one step", g.id[k]));
  }
  for (std::size_t k = 0; k < n; ++k)  // the engine's blow-up check would stop at once, blaming the time step
    if (g.active[k] && limits.check(g.x[k], g.y[k], 0, 0, 0) != BlowUp::none)
      corrupt(fmt::format("grain {} is outside the {} (x = {:.6g} m, y = {:.6g} m)", g.id[k],
                          limits.hopper ? "hopper" : "domain", g.x[k], g.y[k]));

  // Pair list: i < j < n, one spring and force per pair.
  const std::size_t np = p.i.size();
  if (np >= (std::size_t(1) << 31)) corrupt(fmt::format("{} pairs", np));
  if (p.j.size() != np) corrupt(fmt::format("pair arrays i, j have {} and {} entries", np, p.j.size()));
  for (const auto* v : {&p.xi, &p.fx, &p.fy, &p.ft})
    if (v->size() != np) corrupt(fmt::format("a pair array has {} entries, the pair count is {}", v->size(), np));
  for (std::size_t k = 0; k < np; ++k)
    if (!(p.i[k] < p.j[k] && p.j[k] < n)) corrupt(fmt::format("pair {} = ({}, {}) with {} grains", k, p.i[k], p.j[k], n));
  require_finite(p.xi, "pair xi"), require_finite(p.fx, "pair fx"), require_finite(p.fy, "pair fy");
  require_finite(p.ft, "pair ft");

  // Wall list: wall indices in range; its CSR is read by a rebuild even when stale.
  const std::size_t nw = wl.wall.size();
  for (const auto* v : {&wl.xi, &wl.fx, &wl.fy})
    if (v->size() != nw) corrupt(fmt::format("a wall-contact array has {} entries, expected {}", v->size(), nw));
  for (std::size_t e = 0; e < nw; ++e)
    if (wl.wall[e] >= wall_count) corrupt(fmt::format("wall contact {} names wall {} of {}", e, wl.wall[e], wall_count));
  require_finite(wl.xi, "wall xi"), require_finite(wl.fx, "wall fx"), require_finite(wl.fy, "wall fy");

  if (!c.need_build) {
    // Current lists: the force passes walk them without checks.
    require_csr(p.gather_start, n, p.gather_entry.size(), "gather_start");
    if (p.gather_entry.size() != 2 * np)
      corrupt(fmt::format("gather_entry has {} entries for {} pairs", p.gather_entry.size(), np));
    for (std::size_t a = 0; a < n; ++a)
      for (std::uint32_t e = p.gather_start[a]; e < p.gather_start[a + 1]; ++e) {
        const std::uint32_t code = p.gather_entry[e], k = code >> 1;
        if (k >= np || ((code & 1u) ? p.j[k] : p.i[k]) != a)
          corrupt(fmt::format("gather_entry[{}] = {} does not name a pair of grain {}", e, code, a));
      }
    require_csr(wl.start, n, nw, "wall start");
  } else if (!wl.start.empty()) {
    // Stale lists (grains added or recycled since): a rebuild reads the wall springs of the
    // first start.size() - 1 grains; the gather index is rebuilt without being read.
    if (wl.start.size() > n + 1) corrupt(fmt::format("wall start has {} entries for {} grains", wl.start.size(), n));
    require_csr(wl.start, wl.start.size() - 1, nw, "wall start");
  }

  // Recycling queue: inactive grains, each once. An inactive grain not in it was removed
  // for good (RemoveMode::leave) and stays inactive.
  std::fill(seen.begin(), seen.end(), 0);
  for (const std::uint32_t id : queue) {
    if (id >= n) corrupt(fmt::format("recycling queue names grain {} of {}", id, n));
    if (seen[id]) corrupt(fmt::format("recycling queue names grain {} twice", id));
    seen[id] = 1;
  }
  for (std::size_t k = 0; k < n; ++k)
    if (g.active[k] && seen[g.id[k]]) corrupt(fmt::format("grain {} is active but in the recycling queue", g.id[k]));

  // Counters.
  if (c.step >= (std::uint64_t(1) << 53)) corrupt(fmt::format("step counter {}", c.step));
  if (!(std::isfinite(c.max_disp2_m2) && c.max_disp2_m2 >= 0)) corrupt("displacement since the last build");
  const double sort_every = scene.neighbor.sort_interval_builds;
  if (double(c.builds_since_sort) > std::max(sort_every, 0.0))
    corrupt(fmt::format("builds since the last sort {} (sort every {:g})", c.builds_since_sort, sort_every));

  // Overlaps: the file must hold a state the engine could have reached.
  const double ov = max_active_overlap_fraction(g), lim = scene.safety.max_overlap_fraction;
  if (ov > lim)
    corrupt(fmt::format("two grains overlap by {:.3g} of the smaller radius (limit safety.max_overlap_fraction = {:g})",
                        ov, lim));
}

}  // namespace hopper
