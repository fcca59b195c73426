#include "run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/binary_io.hpp"
#include "core/material.hpp"
#include "core/rng.hpp"
#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "io/sha256.hpp"
#include "io/snapshot_writer.hpp"
#include "measure/outlet_flow.hpp"
#include "measure/packing.hpp"
#include "mixture.hpp"
#include "progress.hpp"

namespace hopper {
namespace {

constexpr const char* kPileMagic = "HOPPER-PILE-1";

double elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

FillInfo pour_and_settle(const Scene& s, Simulator& sim, Rng& rng, Progress& pr) {
  FillInfo f;
  MixturePlan plan = plan_mixture(s, rng);
  const double W = s.hopper.width_m, H = s.hopper.height_m, Hb = s.hopper.baffle_height_m;
  const double Hp = s.fill.fill_height_m, phi = s.fill.fill_packing_estimate;
  const double dmax = s.max_diameter(), gap = 0.05 * s.grains.small_diameter_m;
  const bool by_count = s.fill.grain_count > 0;
  const double t0 = sim.time();
  pr.phase("pour", t0, 0, sim.step());
  // Grain area to pour: the estimate for the fill height, corrected once the pile has landed
  // (the pour stops at the fill height, not at a grain count, unless fill.grain_count is set).
  double target_area = by_count ? 1e300 : phi * W * (Hp - Hb), poured_area = 0;
  std::size_t next = 0;
  double last_space = -1;
  int corrections = 0;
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
    if (more) {
      // Pour when a band of 40 % of the hopper (or all the rest needs) is free above the pile,
      // or when the pile has stopped sinking and at least one layer of grains fits.
      const double rest = std::min(target_area - poured_area, 1e3 * W * H);
      const double need = std::min(0.4 * (H - Hb), rest / (s.fill.pour_packing_fraction * W) + 2 * dmax);
      if ((space >= 4 * dmax && space >= need) || (landed && space >= 1.2 * dmax)) {
        const std::size_t first = next;
        auto batch = pour_batch(plan, next, gap, y0, W - gap, y1, s.fill.pour_packing_fraction, rest, rng);
        for (std::size_t k = first; k < next; ++k) poured_area += M_PI * plan.radius[k] * plan.radius[k];
        sim.add_grains(batch);
        last_space = -1;
      } else if (landed && space < 1.2 * dmax) {
        throw SimulationError(fmt::format("{}: fill.fill_height_mm: the hopper is full ({} grains, pile top {:.1f} mm) "
                                          "before the pour ended; lower fill.fill_height_mm or fill.grain_count",
                                          s.source, next, top * 1e3));
      }
    }
    sim.advance(s.fill.pour_interval_s);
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

  const double unit = s.small_mass() * s.gravity.effective() * s.grains.small_diameter_m;  // m_S g* d_S
  const double t1 = sim.time();
  pr.phase("settle", t1, 0, sim.step());
  while (true) {
    sim.advance(s.settle.check_interval_s);
    pr.update(sim.time(), sim.step());
    f.ke_per_grain = sim.kinetic_energy() / double(sim.grain_count()) / unit;
    if (f.ke_per_grain < s.settle.ke_threshold) {
      f.settled = true;
      break;
    }
    if (sim.time() - t1 > s.settle.max_time_s) break;
  }
  f.settle_time_s = sim.time() - t1;
  Snapshot snap;
  sim.snapshot(snap);
  const double margin = std::min(5 * dmax, 0.25 * W);
  const Rect bulk = bulk_region(snap, W, Hb, margin);
  f.bulk_region[0] = bulk.x0, f.bulk_region[1] = bulk.y0, f.bulk_region[2] = bulk.x1, f.bulk_region[3] = bulk.y1;
  f.bulk_packing = bulk.y1 > bulk.y0 ? packing_fraction(snap, bulk) : NAN;
  f.pile_top_m = surface_height(snap, W, 2 * dmax);
  pr.done(fmt::format("{} after {:.3g} s: KE per grain {:.3g} m_S g* d_S, surface {:.1f} mm, bulk packing {:.4f}",
                      f.settled ? "settled" : "NOT settled (settle.max_time_s reached)", f.settle_time_s,
                      f.ke_per_grain, f.pile_top_m * 1e3, f.bulk_packing));
  return f;
}

void put_fill(std::ostream& o, const FillInfo& f) {
  bin::put(o, f.n_small), bin::put(o, f.n_big), bin::put(o, f.mass_fraction_big), bin::put(o, f.pour_time_s),
      bin::put(o, f.settle_time_s), bin::put(o, std::uint8_t(f.settled)), bin::put(o, f.ke_per_grain),
      bin::put(o, f.pile_top_m), bin::put(o, f.bulk_packing);
  for (double v : f.bulk_region) bin::put(o, v);
  bin::put_str(o, f.pile_from);
}

void get_fill(std::istream& in, FillInfo& f) {
  std::uint8_t settled = 0;
  bin::get(in, f.n_small), bin::get(in, f.n_big), bin::get(in, f.mass_fraction_big), bin::get(in, f.pour_time_s),
      bin::get(in, f.settle_time_s), bin::get(in, settled), bin::get(in, f.ke_per_grain), bin::get(in, f.pile_top_m),
      bin::get(in, f.bulk_packing);
  for (double& v : f.bulk_region) bin::get(in, v);
  bin::get_str(in, f.pile_from);
  f.settled = settled != 0;
}

void save_pile(const std::string& path, const Scene& s, const Simulator& sim, const FillInfo& f, const Rng& rng) {
  write_atomic(
      path,
      [&](std::ostream& o) {
        o.write(kPileMagic, std::streamsize(std::char_traits<char>::length(kPileMagic)));
        bin::put_str(o, fill_hash(s, sim.engine_name()));
        bin::put_str(o, sim.engine_name());
        put_fill(o, f);
        bin::put(o, rng.state());
        sim.save_state(o);
      },
      true);
}

FillInfo load_pile(const std::string& path, const Scene& s, Simulator& sim, Rng& rng, bool any_fill) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(fmt::format("{}: cannot open the pile file", path));
  FillInfo f;
  try {
    bin::expect_magic(in, kPileMagic);
    std::string hash, engine;
    bin::get_str(in, hash), bin::get_str(in, engine);
    if (engine != sim.engine_name())
      throw SceneError(fmt::format("{}: the pile was made by engine '{}', not '{}'", path, engine, sim.engine_name()));
    if (!any_fill && hash != fill_hash(s, engine))
      throw SceneError(fmt::format("{}: the pile was made from a different scene (fill hash differs: only "
                                   "hopper.outlet_mm, [run] and [output] may change between fill and run)",
                                   path));
    get_fill(in, f);
    std::array<std::uint64_t, 4> st;
    bin::get(in, st);
    rng.set_state(st);
    sim.load_state(in);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const SceneError*>(&e)) throw;
    throw SceneError(fmt::format("{}: {}", path, e.what()));
  }
  f.pile_from = path;
  return f;
}

struct SnapshotSink {
  const Scene& s;
  const RunOptions& opt;
  RunResult& res;
  double next_t = 0;
  int count = 0;
  double open_t = -1;  // the first call's time: the outlet opening (hopper) or the start (free)
  void maybe_write(const Snapshot& snap) {
    if (opt.out_dir.empty() || !opt.write_snapshots) return;
    if (s.output.snapshot_interval_s <= 0 && !s.output.dense_window_on()) return;
    if (open_t < 0) open_t = snap.time_s;
    if (snap.time_s + 1e-12 < next_t) return;
    next_t = open_t + s.output.next_snapshot_s(snap.time_s - open_t);
    const std::string base = fmt::format("{}/snapshots/snap_{:05d}", opt.out_dir, count++);
    if (s.output.csv) write_snapshot_csv(base + ".csv", snap), res.snapshots.push_back(base + ".csv");
    if (s.output.vtp) write_snapshot_vtp(base + ".vtp", snap), res.snapshots.push_back(base + ".vtp");
  }
};

}  // namespace

std::string fill_hash(const Scene& s, const std::string& engine) {
  std::istringstream in(canonical_toml(s));
  std::string line, section, kept = "engine = " + engine + "\n";
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[' && line[1] != '[') section = line;
    if (section == "[run]" || section == "[output]") continue;
    if (section == "[hopper]" && line.rfind("outlet_mm", 0) == 0) continue;
    kept += line + "\n";
  }
  return sha256_hex(kept);
}

void require_stable(const Scene& s) {
  const auto st = stability(s);
  if (st.ok) return;
  if (!s.time.allow_unstable) throw SceneError(st.message);
  fmt::print(stderr, "warning: {}: time.dt_s = {:g} s exceeds the stability limit {:.4g} s; running anyway "
                     "(time.allow_unstable = true), blow-up detection on\n",
             s.source, s.time.dt_s, st.dt_limit_s);
}

namespace {

constexpr const char* kCheckpointMagic = "HOPPER-CHECKPOINT-2";

// Where a run stands: phase 0 is the transient, 1 the measurement; k samples done in it.
struct Cursor {
  std::int32_t phase = 0;
  std::int64_t k = 0;
  double measured_wall_s = 0;
  std::uint64_t measured_steps = 0;
};

void save_checkpoint(const std::string& path, const Scene& s, const Simulator& sim, const RunResult& r,
                     const OutletFlowCounter& counter, const SnapshotSink& sink, const Cursor& cur, const Rng& rng) {
  write_atomic(
      path,
      [&](std::ostream& o) {
        o.write(kCheckpointMagic, std::streamsize(std::char_traits<char>::length(kCheckpointMagic)));
        bin::put_str(o, sha256_hex(canonical_toml(s)));
        bin::put_str(o, sim.engine_name());
        put_fill(o, r.fill);
        bin::put(o, rng.state());
        bin::put(o, cur);
        counter.save(o);
        bin::put(o, sink.next_t), bin::put(o, sink.count), bin::put(o, sink.open_t);
        bin::put(o, std::uint64_t(r.snapshots.size()));
        for (const auto& f : r.snapshots) bin::put_str(o, f);
        bin::put_vec(o, r.t_s), bin::put_vec(o, r.flow_rate), bin::put_vec(o, r.kinetic_energy_j);
        sim.save_state(o);
      },
      true);
}

void load_checkpoint(const std::string& path, const Scene& s, Simulator& sim, RunResult& r, OutletFlowCounter& counter,
                     SnapshotSink& sink, Cursor& cur, Rng& rng) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(fmt::format("{}: no checkpoint to resume from", path));
  try {
    bin::expect_magic(in, kCheckpointMagic);
    std::string hash, engine;
    bin::get_str(in, hash), bin::get_str(in, engine);
    if (engine != sim.engine_name())
      throw SceneError(fmt::format("{}: the checkpoint is of engine '{}', not '{}'", path, engine, sim.engine_name()));
    if (hash != sha256_hex(canonical_toml(s)))
      throw SceneError(fmt::format("{}: the checkpoint was written for a different scene (or other --set/--seed)", path));
    get_fill(in, r.fill);
    std::array<std::uint64_t, 4> st;
    bin::get(in, st);
    rng.set_state(st);
    bin::get(in, cur);
    counter.load(in);
    bin::get(in, sink.next_t), bin::get(in, sink.count), bin::get(in, sink.open_t);
    std::uint64_t n = 0;
    bin::get(in, n);
    r.snapshots.resize(n);
    for (auto& f : r.snapshots) bin::get_str(in, f);
    bin::get_vec(in, r.t_s), bin::get_vec(in, r.flow_rate), bin::get_vec(in, r.kinetic_energy_j);
    sim.load_state(in);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const SceneError*>(&e)) throw;
    throw SceneError(fmt::format("{}: {}", path, e.what()));
  }
}

}  // namespace

RunResult run_scene(const Scene& s, Simulator& sim, const RunOptions& opt) {
  require_stable(s);
  RunResult res;
  res.engine = sim.engine_name();
  Progress pr(opt.progress);
  const auto wall0 = std::chrono::steady_clock::now();
  const std::uint64_t step0 = sim.step();
  const bool hopper = s.kind == SceneKind::hopper;
  Rng rng(s.seed);
  SnapshotSink sink{s, opt, res};
  OutletFlowCounter counter(s.hopper.baffle_height_m);
  Cursor cur;
  Snapshot snap;
  const double dt_sample = s.run.sample_interval_s, m_s = s.small_mass();
  const std::string ckpt = opt.out_dir.empty() ? "" : opt.out_dir + "/checkpoint.bin";

  if (opt.resume) {
    if (ckpt.empty()) throw SceneError("--resume needs an output folder");
    load_checkpoint(ckpt, s, sim, res, counter, sink, cur, rng);
  } else if (hopper) {
    if (!opt.pile_in.empty()) {
      res.fill = load_pile(opt.pile_in, s, sim, rng, opt.pile_any_fill);
    } else {
      res.fill = pour_and_settle(s, sim, rng, pr);
      if (!opt.out_dir.empty()) save_pile(opt.out_dir + "/pile.bin", s, sim, res.fill, rng);
    }
    if (opt.fill_only) {
      res.grains = sim.grain_count();
      res.wall_s = elapsed(wall0);
      res.steps = sim.step() - step0;
      return res;
    }
    sim.set_outlet_open(true);
    sim.snapshot(snap);
    counter.update(snap);
    sink.maybe_write(snap);
  } else {
    cur.phase = 1;  // free scenes have no transient
    sim.snapshot(snap);
    sink.maybe_write(snap);
  }
  res.grains = sim.grain_count();

  const std::int64_t n_phase[2] = {hopper ? std::llround(s.run.transient_s / dt_sample) : 0,
                                   std::llround(s.run.duration_s / dt_sample)};
  const double every = s.output.checkpoint_interval_s;
  double next_ckpt = sim.time() + every;
  for (; cur.phase < 2; ++cur.phase, cur.k = 0) {
    const bool measuring = cur.phase == 1;
    const double t_end = sim.time() + double(n_phase[cur.phase] - cur.k) * dt_sample;
    pr.phase(!measuring ? "transient" : hopper ? "measure" : "run", sim.time(), t_end, sim.step());
    while (cur.k < n_phase[cur.phase]) {
      const auto w0 = std::chrono::steady_clock::now();
      const std::uint64_t st0 = sim.step();
      const double ta = sim.time();
      sim.advance(dt_sample);
      sim.snapshot(snap);
      const double mass = hopper ? counter.update(snap) : 0.0;
      if (measuring) {
        res.t_s.push_back(sim.time());
        if (hopper) res.flow_rate.push_back(mass / m_s / (sim.time() - ta));
        res.kinetic_energy_j.push_back(sim.kinetic_energy());
      }
      sink.maybe_write(snap);
      ++cur.k;
      if (measuring) cur.measured_wall_s += elapsed(w0), cur.measured_steps += sim.step() - st0;
      pr.update(sim.time(), sim.step());
      const bool stop = opt.stop && *opt.stop;
      if (!ckpt.empty() && (stop || (every > 0 && sim.time() >= next_ckpt - 1e-12))) {
        save_checkpoint(ckpt, s, sim, res, counter, sink, cur, rng);
        next_ckpt = sim.time() + every;
      }
      if (stop)
        throw Interrupted(fmt::format("interrupted at t = {:.6g} s; checkpoint written to {} (continue with "
                                      "--resume)",
                                      sim.time(), ckpt.empty() ? "nowhere (no output folder)" : ckpt));
    }
    if (!measuring) pr.done("outlet open, transient discarded");
  }
  res.measured_wall_s = cur.measured_wall_s;
  res.particle_steps_per_s =
      cur.measured_wall_s > 0 ? double(cur.measured_steps) * double(sim.grain_count()) / cur.measured_wall_s : 0;
  if (hopper) {
    res.flow = block_average(res.flow_rate, int(s.run.block_count));
    pr.done(fmt::format("flow rate {:.1f} +- {:.1f} m_S/s ({})", res.flow.mean, res.flow.stderr_,
                        res.flow.steady ? "steady" : "NOT steady"));
  } else {
    pr.done("done");
  }
  sim.snapshot(res.final_state);
  for (auto g : res.final_state.generation) res.recycled += g;
  res.steps = sim.step() - step0;
  res.wall_s = elapsed(wall0);
  return res;
}

}  // namespace hopper
