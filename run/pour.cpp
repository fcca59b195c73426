#include "run/pour.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "measure/packing.hpp"
#include "run/mixture.hpp"
#include "run/run.hpp"

namespace hopper {
namespace {
[[noreturn]] void throw_interrupted(const char* phase, double t) {
  throw Interrupted(fmt::format("interrupted during the {} at t = {:.6g} s; a fill is not checkpointed: it "
                                "restarts from the beginning when run again",
                                phase, t));
}
}  // namespace

void pour(const Scene& s, Simulator& sim, Rng& rng, Progress& pr, FillInfo& f) {
  MixturePlan plan = plan_mixture(s, rng);
  const double W = s.hopper.width_m, H = s.hopper.height_m, Hb = s.hopper.baffle_height_m;
  const double Hp = s.fill.fill_height_m, phi = s.fill.fill_packing_estimate;
  const double dmax = s.max_diameter(), gap = 0.05 * s.grains.small_diameter_m;
  const bool by_count = s.fill.grain_count > 0;
  const bool rain = s.fill.rain_band_m > 0;
  const double t0 = sim.time();
  pr.phase("pour", t0, 0, sim.step());
  // Grain area to pour: the estimate for the fill height, corrected once the pile has landed
  // (the pour stops at the fill height, not at a grain count, unless fill.grain_count is set).
  double target_area = by_count ? 1e300 : phi * W * (Hp - Hb), poured_area = 0;
  std::size_t next = 0;
  double last_space = -1;
  int corrections = 0;
  // One batch: random sequential addition into [lo, hi] across the hopper, at rest.
  auto release = [&](double lo, double hi, double rest) {
    const std::size_t first = next;
    auto batch = pour_batch(plan, next, gap, lo, W - gap, hi, s.fill.pour_packing_fraction, rest, rng);
    for (std::size_t k = first; k < next; ++k) poured_area += M_PI * plan.radius[k] * plan.radius[k];
    sim.add_grains(batch);
    last_space = -1;
  };
  auto hopper_full = [&](double top) {
    throw SimulationError(fmt::format("{}: fill.fill_height_mm: the hopper is full ({} grains, pile top {:.1f} mm) "
                                      "before the pour ended; lower fill.fill_height_mm or fill.grain_count",
                                      s.source, next, top * 1e3));
  };
  while (true) {
    double top = sim.max_grain_top();
    if (!std::isfinite(top)) top = Hb;
    const double y0 = top + gap, y1 = H - gap, space = y1 - y0;
    const bool landed = last_space >= 0 && space <= last_space + 0.01 * dmax;
    last_space = space;
    const bool more = next < plan.radius.size() && poured_area < target_area;
    if (!more && landed) {
      Snapshot snap;
      sim.snapshot(snap);
      const double surface = surface_height(snap, W, 2 * dmax);
      if (by_count || next >= plan.radius.size() || surface >= Hp - 0.5 * s.grains.small_diameter_m ||
          corrections >= 4)
        break;
      target_area = poured_area + phi * W * (Hp - surface);  // top up to the fill height
      ++corrections;
      continue;
    }
    if (more && rain) {
      // The rain: a band of fill.rain_band_mm released at rest fill.drop_height_mm above the
      // top of the pile (the hopper top caps it), once every grain in flight is below that
      // height; it falls the drop height onto the pile (impact speed about sqrt(2 g* drop)).
      // The pile's top is that of the grains at rest (slower than 0.25 sqrt(g* d_S): a released
      // band passes that speed within 7 ms of its fall), not of those in flight.
      const double rest = std::min(target_area - poured_area, 1e3 * W * H);
      Snapshot snap;
      sim.snapshot(snap);
      const double v_rest2 = 0.0625 * s.gravity.effective() * s.grains.small_diameter_m;
      double pile_top = Hb;
      for (std::size_t k = 0; k < snap.size(); ++k)
        if (snap.active[k] && snap.vx[k] * snap.vx[k] + snap.vy[k] * snap.vy[k] <= v_rest2)
          pile_top = std::max(pile_top, snap.y[k] + snap.radius[k]);
      const double band = s.fill.rain_band_m;
      const double yb = std::min(pile_top + gap + s.fill.drop_height_m, y1 - band);
      if (yb >= y0) {
        release(yb, yb + band, rest);
      } else if (landed && space < 1.2 * dmax) {
        hopper_full(top);
      } else if (landed && yb == y1 - band) {  // the pile within a band of the top: the last band thinner
        release(y0, y1, rest);
      }
    } else if (more) {
      // Pour when a band of 40 % of the hopper (or all the rest needs) is free above the pile,
      // or when the pile has stopped sinking and at least one layer of grains fits.
      const double rest = std::min(target_area - poured_area, 1e3 * W * H);
      const double need = std::min(0.4 * (H - Hb), rest / (s.fill.pour_packing_fraction * W) + 2 * dmax);
      if ((space >= 4 * dmax && space >= need) || (landed && space >= 1.2 * dmax)) {
        release(y0, y1, rest);
      } else if (landed && space < 1.2 * dmax) {
        hopper_full(top);
      }
    }
    sim.advance(s.fill.pour_interval_s);
    if (sim.stop_requested()) throw_interrupted("pour", sim.time());
    pr.update(sim.time(), sim.step(), fmt::format("poured {}, free band {:.0f} mm", next, space * 1e3));
    if (sim.time() - t0 > s.fill.max_time_s)
      throw SimulationError(fmt::format("{}: fill.max_time_s: the pour did not finish in {:g} s ({} grains poured, "
                                        "free band above the pile {:.3g} mm); raise fill.max_time_s",
                                        s.source, s.fill.max_time_s, next, space * 1e3));
  }
  const MixtureCount mc = count_poured(plan, next);
  f.n_small = mc.n_small, f.n_big = mc.n_big, f.mass_fraction_big = mc.mass_fraction_big;
  f.pour_time_s = sim.time() - t0;
  pr.done(fmt::format("{} grains poured ({} small, {} big, X_B = {:.4f})", next, f.n_small, f.n_big,
                      f.mass_fraction_big));
}

void require_settled(const Scene& s, const FillInfo& f) {
  // A pile still moving is not the paper's settled pile: its packing and the flow from it
  // mean nothing unless the scene says it knows (settle.allow_unsettled).
  const std::string what =
      fmt::format("{}: settle.max_time_s: the pile did not settle in {:g} s: kinetic energy per grain {:.3g} m_S g* d_S, "
                  "above settle.ke_threshold = {:g}",
                  s.source, s.settle.max_time_s, f.ke_per_grain, s.settle.ke_threshold);
  if (!s.settle.allow_unsettled)
    throw SimulationError(what + "; raise settle.max_time_s or set settle.allow_unsettled = true");
  fmt::print(stderr, "warning: {}; going on (settle.allow_unsettled = true)\n", what);
}

void settle(const Scene& s, Simulator& sim, Progress& pr, FillInfo& f) {
  const double unit = s.small_mass() * s.gravity.effective() * s.grains.small_diameter_m;  // m_S g* d_S
  const double t1 = sim.time();
  pr.phase("settle", t1, 0, sim.step());
  Snapshot snap;
  while (true) {
    sim.advance(s.settle.check_interval_s);
    if (sim.stop_requested()) throw_interrupted("settle", sim.time());
    pr.update(sim.time(), sim.step());
    sim.snapshot(snap);
    f.ke_per_grain = kinetic_energy(snap) / double(sim.grain_count()) / unit;
    if (f.ke_per_grain < s.settle.ke_threshold) {
      f.settled = true;
      break;
    }
    if (sim.time() - t1 > s.settle.max_time_s) break;
  }
  f.settle_time_s = sim.time() - t1;  // snap holds the last checked state
  f.pile_top_m = surface_height(snap, s.hopper.width_m, 2 * s.max_diameter());
  pr.done(fmt::format("{} after {:.3g} s: KE per grain {:.3g} m_S g* d_S, surface {:.1f} mm",
                      f.settled ? "settled" : "NOT settled (settle.max_time_s reached)", f.settle_time_s,
                      f.ke_per_grain, f.pile_top_m * 1e3));
  if (!f.settled) require_settled(s, f);
}

}  // namespace hopper
