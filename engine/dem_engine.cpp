#include "dem_engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

#include "contact_kinematics.hpp"
#include "pair_kernel.hpp"
#include "core/hopper_walls.hpp"
#include "core/material.hpp"
#include "core/segment_geometry.hpp"

namespace hopper {

// A step has three parallel regions; with 2 threads each costs a fork and a barrier of
// 9.3 us at best with passive waits (bench/omp_region_cost.sh), against 38 ns per grain
// and step on one thread (data/bench/cpp-2core.csv) and a 1.9x speed-up of the work at
// best: 2 threads win only from 3 x 9.3 us / (38 ns x (1 - 1/1.9)) = 1,550 grains. On
// fewer they only cost (issue 22: 90 grains ran 2.3x slower on 2 threads). bench/REPORT.md,
// "Threads", has the measurement. The brief spins of today's waits (GOMP_SPINCOUNT=300)
// make a region cheaper on a quiet machine; the threshold keeps the sleeping waits' cost,
// which is what a region costs when the partner's core is busy.
const std::size_t DemEngine::kParallelMinGrains = 1500;

DemEngine::DemEngine(const Scene& scene, int threads)
    : scene_(scene), threads_(std::max(threads, 1)), dt_(scene.time.dt_s), g_star_(scene.gravity.effective()) {
  select_simd_target_from_env();  // HOPPER_SIMD (pair_kernel.hpp)
  use_material();
  plate_ = scene.plate.on();
  plate_dv_ = 0.5 * dt_ * scene.plate.friction * scene.gravity.normal();
  plate_dw_r_ = 0.5 * dt_ * (4.0 / 3.0) * scene.plate.spin() * scene.gravity.normal();
  skin_ = scene.neighbor.skin_fraction * scene.grains.small_diameter_m;
  if (scene.kind == SceneKind::free && !scene.grains_init.empty()) {
    double dmin = 1e300;
    for (const auto& gi : scene.grains_init) dmin = std::min(dmin, gi.diameter_m);
    skin_ = scene.neighbor.skin_fraction * dmin;
  }
  walls_ = scene_walls(scene, false);
  wall_on_.assign(walls_.size(), 1);

  // Cell grid: cells hold any pair within cutoff in neighbouring cells.
  const double cell = scene.max_diameter() + skin_;
  double x0, x1, y0, y1;
  if (scene.kind == SceneKind::hopper) {
    x0 = 0, x1 = scene.hopper.width_m, y0 = -2 * cell, y1 = scene.hopper.height_m + 2 * cell;
  } else if (scene.domain.xmax_m > scene.domain.xmin_m) {
    x0 = scene.domain.xmin_m, x1 = scene.domain.xmax_m, y0 = scene.domain.ymin_m, y1 = scene.domain.ymax_m;
  } else {
    x0 = y0 = 1e300, x1 = y1 = -1e300;
    for (const auto& gi : scene.grains_init)
      x0 = std::min(x0, gi.x_m), x1 = std::max(x1, gi.x_m), y0 = std::min(y0, gi.y_m), y1 = std::max(y1, gi.y_m);
    for (const auto& w : walls_)
      x0 = std::min({x0, w.x0_m, w.x1_m}), x1 = std::max({x1, w.x0_m, w.x1_m}),
      y0 = std::min({y0, w.y0_m, w.y1_m}), y1 = std::max({y1, w.y0_m, w.y1_m});
    const double margin = 20 * scene.max_diameter();
    x0 -= margin, x1 += margin, y0 -= margin, y1 += margin;
  }
  grid_.x0 = x0, grid_.y0 = y0;
  grid_.cell = cell;
  while (((x1 - x0) / grid_.cell + 1) * ((y1 - y0) / grid_.cell + 1) > 4e6) grid_.cell *= 2;  // huge boxes
  grid_.nx = std::max(1, int(std::ceil((x1 - x0) / grid_.cell)));
  grid_.ny = std::max(1, int(std::ceil((y1 - y0) / grid_.cell)));

  limits_ = blow_up_limits(scene);
  recycle_every_ = std::max<std::int64_t>(1, std::llround(scene.recycle.check_interval_s / dt_));
  sanity_every_ = std::max<std::int64_t>(1, std::llround(scene.safety.check_interval_s / dt_));

  if (scene.kind == SceneKind::free) {
    std::vector<GrainSpec> init;
    for (const auto& gi : scene.grains_init)
      init.push_back({gi.x_m, gi.y_m, gi.vx_m_s, gi.vy_m_s, gi.omega_rad_s, 0.5 * gi.diameter_m, 0});
    add_grains(init);
  }
}

void DemEngine::add_grains(std::span<const GrainSpec> add) {
  const std::size_t n0 = g_.size(), n = n0 + add.size();
  g_.for_each_array([n](auto& v) { v.resize(n); });
  for (std::size_t k = 0; k < add.size(); ++k) {
    const GrainSpec& s = add[k];
    const std::size_t a = n0 + k;
    const double m = disk_mass(scene_, s.radius);
    g_.x[a] = s.x, g_.y[a] = s.y, g_.vx[a] = s.vx, g_.vy[a] = s.vy, g_.omega[a] = s.omega;
    g_.radius[a] = s.radius, g_.inv_mass[a] = 1.0 / m, g_.inv_inertia[a] = 2.0 / (m * s.radius * s.radius);
    g_.fx[a] = 0, g_.fy[a] = -m * g_star_, g_.torque[a] = 0;  // new grains touch nothing
    g_.id[a] = std::uint32_t(a), g_.generation[a] = 0, g_.species[a] = s.species, g_.active[a] = 1, g_.fresh[a] = 1;
  }
  index_of_id_.resize(n);
  for (std::size_t a = n0; a < n; ++a) index_of_id_[a] = std::uint32_t(a);  // edits before the next build
  queue_.reserve(n), near_.reserve(n);  // recycling never allocates later
  need_build_ = true;
}

void DemEngine::use_material() {
  gg_ = grain_grain_material(scene_);
  gw_ = grain_wall_material(scene_);
  friction_ = scene_.material.friction > 0 || scene_.material.wall_friction > 0;
}

void DemEngine::set_contact_material(double friction, double wall_friction, double restitution) {
  // Without friction a spring is not advanced (pair_forces<false>) or is held at the cap 0
  // (mu = 0 beside a wall friction): either way no history of a frictional contact.
  const bool gg_was_off = !friction_ || gg_.mu == 0, gw_was_off = !friction_ || gw_.mu == 0;
  scene_.material.friction = friction;
  scene_.material.wall_friction = wall_friction;
  scene_.material.restitution = restitution;
  use_material();
  if (gg_was_off && gg_.mu > 0) std::fill(pairs_.xi.begin(), pairs_.xi.end(), 0.0);
  if (gw_was_off && gw_.mu > 0) std::fill(walls_list_.xi.begin(), walls_list_.xi.end(), 0.0);
}

void DemEngine::set_outlet_open(bool open) {
  if (scene_.kind != SceneKind::hopper || open == outlet_open_) return;
  outlet_open_ = open;
  // Wall indices: 0, 1 side walls; then the floor (closed) or two baffles (open); explicit walls after.
  // The floor's springs are dropped with it; the half-step of its force already applied is negligible.
  walls_ = scene_walls(scene_, open);
  wall_on_.assign(walls_.size(), 1);
  walls_list_ = WallList{};
  need_build_ = true;
}

void DemEngine::rebuild_lists(bool sort) {
  builder_.build(g_, walls_, wall_on_, grid_, skin_, sort, pairs_, walls_list_);
  for (std::size_t k = 0; k < g_.size(); ++k) index_of_id_[g_.id[k]] = std::uint32_t(k);
  stats_.list_builds++;
  stats_.pairs = pairs_.size();
  max_disp2_ = 0;
  need_build_ = false;
}

// Runs range(k0, k1) over [0, n) split into one contiguous range per thread, and returns
// the largest value a range returned. On one thread a plain call: even a one-thread
// OpenMP region costs libgomp a team allocated and freed and a futex call, about 1.4 us per
// region here; with two a step that was 60 % of a step at 104 grains and 19 % at 408
// (bench/REPORT.md, "Small scenes"). Each grain's result depends on nothing the split
// changes, and max is exact: the same bits.
template <class Range>
double DemEngine::over_grains(std::size_t n, Range range) const {
  const int nt = team();
  if (nt == 1) return range(std::size_t(0), n);
  double m = 0;
#pragma omp parallel num_threads(nt) reduction(max : m)
  {
    const std::size_t t = std::size_t(omp_get_thread_num()), nth = std::size_t(omp_get_num_threads());
    const std::size_t per = (n + nth - 1) / nth;
    const std::size_t k0 = std::min(n, t * per), k1 = std::min(n, k0 + per);
    m = std::max(m, range(k0, k1));
  }
  return m;
}

namespace {
// The plate's friction over a half step (physics.md §3.1): an impulse against the velocity
// that takes at most dv of the speed and dw of the spin, and stops the grain exactly rather
// than reverse it (capped Coulomb friction: never adds energy, no jitter at rest).
inline void plate_kick(double& vx, double& vy, double& om, double dv, double dw) {
  const double v2 = vx * vx + vy * vy;
  if (v2 <= dv * dv) {
    vx = vy = 0;
  } else {
    const double f = 1.0 - dv / std::sqrt(v2);
    vx *= f, vy *= f;
  }
  om = std::abs(om) <= dw ? 0.0 : om - std::copysign(dw, om);
}
}  // namespace

// Velocity Verlet, first half: v(t + dt/2) = v(t) + a(t) dt/2; x(t + dt) = x(t) + v(t + dt/2) dt.
// With Plate, the plate's friction acts after the half kick (plate_kick).
template <bool Plate>
void DemEngine::drift_and_kick() {
  max_disp2_ = over_grains(g_.size(), [this](std::size_t k0, std::size_t k1) {
    const double h = 0.5 * dt_, dt = dt_;
    [[maybe_unused]] const double pdv = plate_dv_, pdw = plate_dw_r_;
    [[maybe_unused]] const double* __restrict r = g_.radius.data();
    double md2 = 0;
    double* __restrict x = g_.x.data();
    double* __restrict y = g_.y.data();
    double* __restrict vx = g_.vx.data();
    double* __restrict vy = g_.vy.data();
    double* __restrict om = g_.omega.data();
    const double* __restrict fx = g_.fx.data();
    const double* __restrict fy = g_.fy.data();
    const double* __restrict tq = g_.torque.data();
    const double* __restrict im = g_.inv_mass.data();
    const double* __restrict ii = g_.inv_inertia.data();
    const double* __restrict xb = g_.x_built.data();
    const double* __restrict yb = g_.y_built.data();
    const std::uint8_t* __restrict act = g_.active.data();
    for (std::size_t k = k0; k < k1; ++k) {
      if (!act[k]) continue;
      vx[k] += h * fx[k] * im[k];
      vy[k] += h * fy[k] * im[k];
      om[k] += h * tq[k] * ii[k];
      if constexpr (Plate) plate_kick(vx[k], vy[k], om[k], pdv, pdw / r[k]);
      x[k] += dt * vx[k];
      y[k] += dt * vy[k];
      const double dx = x[k] - xb[k], dy = y[k] - yb[k];
      md2 = std::max(md2, dx * dx + dy * dy);
    }
    return md2;
  });
}

// The pair pass (pair_kernel.hpp: SIMD on this CPU's widest target): each pair writes only
// its own slot, so the threads' ranges (static, whole vectors) change no bit.
template <bool Friction>
void DemEngine::pair_forces() {
  const std::size_t np = pairs_.size();
  const PairArrays arr{g_.x.data(),     g_.y.data(),         g_.vx.data(),        g_.vy.data(),
                       g_.omega.data(), g_.radius.data(),    g_.inv_mass.data(),  pairs_.i.data(),
                       pairs_.j.data(), pairs_.xi.data(),    pairs_.fx.data(),    pairs_.fy.data(),
                       pairs_.ft.data()};
  const PairMaterial mat = gg_;
  const double dt = dt_;
  const int nt = team();
  if (nt == 1) {
    pair_pass(arr, mat, dt, Friction, 0, np);
    return;
  }
#pragma omp parallel num_threads(nt)
  {
    const std::size_t t = std::size_t(omp_get_thread_num()), nth = std::size_t(omp_get_num_threads());
    const std::size_t per = ((np + nth - 1) / nth + 15) / 16 * 16;
    const std::size_t k0 = std::min(np, t * per), k1 = std::min(np, k0 + per);
    pair_pass(arr, mat, dt, Friction, k0, k1);
  }
}

// Sums each grain's pair forces in a fixed order, adds its wall contacts and gravity,
// then (with `kick`) the second half of velocity Verlet: v(t + dt) = v(t + dt/2) + a dt/2.
template <bool Friction, bool Plate>
void DemEngine::gather_and_kick(bool kick) {
  over_grains(g_.size(), [this, kick](std::size_t a0, std::size_t a1) {
    const double h = 0.5 * dt_, dt = dt_, gs = g_star_;
    [[maybe_unused]] const double pdv = plate_dv_, pdw = plate_dw_r_;
    const PairMaterial mat = gw_;
    const Segment* walls = walls_.data();
    double* __restrict fxo = g_.fx.data();
    double* __restrict fyo = g_.fy.data();
    double* __restrict tqo = g_.torque.data();
    const double* __restrict x = g_.x.data();
    const double* __restrict y = g_.y.data();
    double* __restrict vx = g_.vx.data();
    double* __restrict vy = g_.vy.data();
    double* __restrict om = g_.omega.data();
    const double* __restrict r = g_.radius.data();
    const double* __restrict im = g_.inv_mass.data();
    const double* __restrict ii = g_.inv_inertia.data();
    const std::uint8_t* __restrict act = g_.active.data();
    const std::uint32_t* __restrict gs0 = pairs_.gather_start.data();
    const std::uint32_t* __restrict ge = pairs_.gather_entry.data();
    const double* __restrict pfx = pairs_.fx.data();
    const double* __restrict pfy = pairs_.fy.data();
    const double* __restrict pft = pairs_.ft.data();
    const std::uint32_t* __restrict ws = walls_list_.start.data();
    const std::uint32_t* __restrict ww = walls_list_.wall.data();
    double* __restrict wxi = walls_list_.xi.data();
    double* __restrict wfx = walls_list_.fx.data();
    double* __restrict wfy = walls_list_.fy.data();
    for (std::size_t a = a0; a < a1; ++a) {
      if (!act[a]) {
        fxo[a] = fyo[a] = tqo[a] = 0;
        continue;
      }
      double fx = 0, fy = 0, ft = 0;
      for (std::uint32_t e = gs0[a]; e < gs0[a + 1]; ++e) {
        const std::uint32_t code = ge[e], k = code >> 1;
        const double s = (code & 1u) ? -1.0 : 1.0;  // the pair's j receives minus the force
        fx += s * pfx[k];
        fy += s * pfy[k];
        ft += pft[k];  // torque R f_t on both grains (see contact_law.hpp frame)
      }
      for (std::uint32_t e = ws[a]; e < ws[a + 1]; ++e) {
        const Point q = closest_point(walls[ww[e]], x[a], y[a]);
        const double dx = x[a] - q.x, dy = y[a] - q.y, d2 = dx * dx + dy * dy;
        if (d2 >= r[a] * r[a]) {
          wxi[e] = 0, wfx[e] = 0, wfy[e] = 0;
          continue;
        }
        const double d = std::sqrt(d2), nx = dx / d, ny = dy / d;  // wall is an infinite-mass, flat "grain"
        const ContactInput c =
            contact_input<Friction>(r[a] - d, nx, ny, vx[a], vy[a], om[a] * r[a], 0.0, r[a], 1.0 / im[a]);
        double unused = 0;
        const ContactForce f = hertz_mindlin(c, mat, dt, Friction ? wxi[e] : unused);
        const double ftw = Friction ? f.f_t : 0.0;
        force_xy(f.f_n, ftw, nx, ny, wfx[e], wfy[e]);
        fx += wfx[e];
        fy += wfy[e];
        ft += ftw;
      }
      fy -= gs / im[a];
      fxo[a] = fx, fyo[a] = fy;
      tqo[a] = Friction ? ft * r[a] : 0.0;
      if (kick) {
        vx[a] += h * fx * im[a];
        vy[a] += h * fy * im[a];
        om[a] += h * tqo[a] * ii[a];
        if constexpr (Plate) plate_kick(vx[a], vy[a], om[a], pdv, pdw / r[a]);
      }
    }
    return 0.0;
  });
}

void DemEngine::compute_forces() {
  if (need_build_) rebuild_lists(false);
  if (friction_) {
    pair_forces<true>();
    gather_and_kick<true, false>(false);  // no kick: the plate does not act
  } else {
    pair_forces<false>();
    gather_and_kick<false, false>(false);
  }
}

void DemEngine::step_once() {
  if (plate_)
    step_passes<true>();
  else
    step_passes<false>();  // the build without plate friction, instruction for instruction
  ++step_;
  if (scene_.kind == SceneKind::hopper && std::int64_t(step_ % std::uint64_t(recycle_every_)) == 0) recycle();
  if (std::int64_t(step_ % std::uint64_t(sanity_every_)) == 0) check_sanity();
}

template <bool Plate>
void DemEngine::step_passes() {
  drift_and_kick<Plate>();
  const double half_skin = 0.5 * skin_;
  if (need_build_ || max_disp2_ > half_skin * half_skin) {
    const bool sort = scene_.neighbor.sort_interval_builds > 0 &&
                      ++builds_since_sort_ >= std::uint64_t(scene_.neighbor.sort_interval_builds);
    if (sort) builds_since_sort_ = 0;
    rebuild_lists(sort);
  }
  if (friction_) {
    pair_forces<true>();
    gather_and_kick<true, Plate>(true);
  } else {
    pair_forces<false>();
    gather_and_kick<false, Plate>(true);
  }
}

void DemEngine::advance(double duration_s) {
  const auto n = std::llround(duration_s / dt_);
  if (need_build_) rebuild_lists(false);
  for (long long k = 0; k < n; ++k) {
    step_once();
    if ((k + 1) % kStopCheckSteps == 0 && stop_requested()) break;
  }
  check_sanity();  // what a caller sees after advance() has always been checked
}

double DemEngine::max_grain_top() const {
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < g_.size(); ++k)
    if (g_.active[k]) top = std::max(top, g_.y[k] + g_.radius[k]);
  return top;
}

void DemEngine::snapshot(Snapshot& s) const {
  const std::size_t n = g_.size();
  s.resize(n);
  s.time_s = time();
  s.step = step_;
  s.outlet_open = outlet_open_;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t o = g_.id[k];  // snapshot order is id order
    s.id[o] = g_.id[k], s.generation[o] = g_.generation[k], s.species[o] = g_.species[k];
    s.active[o] = g_.active[k];
    s.x[o] = g_.x[k], s.y[o] = g_.y[k], s.vx[o] = g_.vx[k], s.vy[o] = g_.vy[k], s.omega[o] = g_.omega[k];
    s.radius[o] = g_.radius[k], s.mass[o] = 1.0 / g_.inv_mass[k];
    double fx = 0, fy = 0, fs = 0, fg = 0;
    std::uint32_t ng = 0;
    if (!need_build_ && k + 1 < pairs_.gather_start.size()) {
      for (std::uint32_t e = pairs_.gather_start[k]; e < pairs_.gather_start[k + 1]; ++e) {
        const std::uint32_t code = pairs_.gather_entry[e], p = code >> 1;
        const double sg = (code & 1u) ? -1.0 : 1.0;
        const double f = std::sqrt(pairs_.fx[p] * pairs_.fx[p] + pairs_.fy[p] * pairs_.fy[p]);  // not hypot: 5x slower
        fx += sg * pairs_.fx[p], fy += sg * pairs_.fy[p], fs += f;
        // A listed pair apart has exactly zero force (pair_force.hpp): one that overlaps is a contact.
        if (pairs_.fx[p] != 0.0 || pairs_.fy[p] != 0.0) fg += f, ++ng;
      }
      for (std::uint32_t e = walls_list_.start[k]; e < walls_list_.start[k + 1]; ++e)
        fx += walls_list_.fx[e], fy += walls_list_.fy[e], fs += std::sqrt(walls_list_.fx[e] * walls_list_.fx[e] + walls_list_.fy[e] * walls_list_.fy[e]);
    }
    s.fx[o] = fx, s.fy[o] = fy, s.f_sum[o] = fs, s.f_grain_sum[o] = fg, s.n_grain_contacts[o] = ng;
  }
}

}  // namespace hopper
