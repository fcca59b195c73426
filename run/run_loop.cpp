// The one loop of a run: phases in order (phases.hpp); a sampled phase advances the
// engine one sample interval at a time and hands each sample to every observer, applies
// what they ask for, and checkpoints. Ctrl-C stops inside a sample, between two steps:
// the checkpoint then holds the half-done sample, and --resume finishes it.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/material.hpp"
#include "core/scene_reader.hpp"
#include "run/derived.hpp"
#include "io/sha256.hpp"
#include "measure/observers.hpp"
#include "run/pour.hpp"
#include "run/progress.hpp"
#include "run/run.hpp"
#include "run/snapshot_files.hpp"
#include "version.hpp"

namespace hopper {
namespace {

double elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Who made these results, from what.
Results results_header(const Scene& s, const std::string& engine, int threads) {
  Results r;
  r.engine = engine, r.version = kVersion, r.git = kGitDescribe, r.build = kBuild, r.seed = s.seed, r.threads = threads;
  const std::string canon = canonical_toml(s);
  r.hopper = s.kind == SceneKind::hopper;
  r.scene = {s.source, r.hopper ? "hopper" : "free", sha256_hex(canon), fill_hash(s, engine), canon};
  for (const auto& q : derived_quantities(s)) r.derived.push_back({q.name, q.value, q.unit});
  return r;
}

nlohmann::json final_grains(const Snapshot& fs) {  // validation scenes: the grains' end state
  nlohmann::json g = nlohmann::json::array();
  for (std::size_t k = 0; k < fs.size(); ++k)
    g.push_back({{"id", fs.id[k]}, {"x_mm", fs.x[k] * 1e3}, {"y_mm", fs.y[k] * 1e3}, {"vx_m_s", fs.vx[k]},
                 {"vy_m_s", fs.vy[k]}, {"omega_rad_s", fs.omega[k]}});
  return g;
}

bool is_empty(const Measurement& m) {
  return m.estimates.empty() && m.values.empty() && m.profiles.empty() && m.series.empty() && m.extra.empty();
}

// Applies the grain edits observers asked for and tells every observer.
void apply_edits(Simulator& sim, const Actions& a, Snapshot& snap, std::vector<std::unique_ptr<Observer>>& obs) {
  if (a.remove.empty() && a.kick.empty()) return;
  sim.remove_grains(a.remove, a.remove_mode);
  sim.kick_grains(a.kick);
  sim.snapshot(snap);
  std::vector<std::uint32_t> ids = a.remove;
  for (const auto& k : a.kick) ids.push_back(k.id);
  for (auto& o : obs) o->on_edit(snap, ids);
}

}  // namespace

void require_stable(const Scene& s) {
  const auto st = stability(s);
  if (st.ok) return;
  if (!s.time.allow_unstable) throw SceneError(st.message);
  fmt::print(stderr, "warning: {}: time.dt_s = {:g} s exceeds the stability limit {:.4g} s; running anyway "
                     "(time.allow_unstable = true), blow-up detection on\n",
             s.source, s.time.dt_s, st.dt_limit_s);
}

RunOutcome run_scene(const Scene& s, Simulator& sim, const RunOptions& opt) {
  require_stable(s);
  Progress pr(opt.progress);
  const auto wall0 = std::chrono::steady_clock::now();
  const std::uint64_t step0 = sim.step();
  const bool hopper = s.kind == SceneKind::hopper;
  sim.set_stop_flag(opt.stop);
  Rng rng(s.seed);
  auto observers = make_observers(s, opt.out_dir);
  if (opt.extra_observers)
    for (auto& o : opt.extra_observers(s)) observers.push_back(std::move(o));
  SnapshotFiles* files = nullptr;
  if (!opt.out_dir.empty() && opt.write_snapshots &&
      (s.output.snapshot_interval_s > 0 || s.output.dense_window_on())) {
    auto f = std::make_unique<SnapshotFiles>(s, opt.out_dir);
    files = f.get();
    observers.push_back(std::move(f));
  }
  for (auto& o : observers) o->bind(observers);
  RunState st;
  st.observers = &observers;
  const std::string ckpt = opt.out_dir.empty() ? "" : opt.out_dir + "/checkpoint.bin";
  if (opt.resume) {
    if (ckpt.empty()) throw SceneError("--resume needs an output folder");
    load_checkpoint(ckpt, s, sim, st, rng);
  } else {
    if (hopper && !opt.pile_in.empty()) st.fill = load_pile(opt.pile_in, s, sim, rng, opt.pile_any_fill);
    st.phases = plan_phases(s, !opt.pile_in.empty(), opt.fill_only);
  }
  const double dt_sample = s.run.sample_interval_s, every = s.output.checkpoint_interval_s;
  const std::int64_t sample_steps = std::llround(dt_sample / sim.time_step());
  double next_ckpt = sim.time() + every;
  bool started = opt.resume;  // a resumed run is inside its current phase
  Cursor& cur = st.cursor;
  Snapshot snap;
  for (; cur.phase < st.phases.size(); ++cur.phase, cur.k = 0, started = false) {
    const Phase p = st.phases[cur.phase];  // a copy: observers may insert phases
    if (!started) {
      if (p.kind == PhaseKind::open) sim.set_outlet_open(true), next_ckpt = sim.time() + every;
      sim.snapshot(snap);
      for (auto& o : observers) o->begin_phase(p.kind, snap);
    }
    if (p.kind == PhaseKind::pour) pour(s, sim, rng, pr, st.fill);
    if (p.kind == PhaseKind::settle) settle(s, sim, pr, st.fill);
    if (is_sampled(p.kind))
      pr.phase(phase_name(p.kind), sim.time(),
               sim.time() + double(p.samples - cur.k) * dt_sample, sim.step());
    while (cur.k < p.samples) {
      const auto w0 = std::chrono::steady_clock::now();
      const std::uint64_t st0 = sim.step();
      if (cur.sample_end_step == 0) cur.sample_end_step = sim.step() + sample_steps, cur.sample_start_s = sim.time();
      sim.advance(double(cur.sample_end_step - sim.step()) * sim.time_step());
      const bool stop = opt.stop && *opt.stop;
      Actions act;
      if (sim.step() >= cur.sample_end_step) {  // a whole sample: measure it
        cur.sample_end_step = 0;
        sim.snapshot(snap);
        const Sample smp{snap, p.kind, sim.time() - cur.sample_start_s, sim, cur.k, p.samples};
        for (auto& o : observers) o->observe(smp, act);
        if (is_measured(p.kind)) {
          st.t_s.push_back(sim.time());
          cur.measured_wall_s += elapsed(w0), cur.measured_steps += sim.step() - st0;
          cur.measured_sim_s += smp.dt_s;
        }
        ++cur.k;
        apply_edits(sim, act, snap, observers);
        if (act.insert_transient_s > 0) {  // a transient, then the rest of this phase
          std::vector<Phase> next = {{PhaseKind::transient, std::llround(act.insert_transient_s / dt_sample)}};
          if (cur.k < p.samples) next.push_back({p.kind, p.samples - cur.k});
          st.phases.insert(st.phases.begin() + std::ptrdiff_t(cur.phase) + 1, next.begin(), next.end());
        }
        if (act.stop_phase || act.insert_transient_s > 0) cur.k = p.samples;
        pr.update(sim.time(), sim.step(), act.why);
      }
      if (!ckpt.empty() && (stop || (every > 0 && sim.time() >= next_ckpt - 1e-12))) {
        save_checkpoint(ckpt, s, sim, st, rng);
        next_ckpt = sim.time() + every;
      }
      if (stop)
        throw Interrupted(fmt::format("interrupted at t = {:.6g} s; checkpoint written to {} (continue with "
                                      "--resume)",
                                      sim.time(), ckpt.empty() ? "nowhere (no output folder)" : ckpt));
    }
    sim.snapshot(snap);
    for (auto& o : observers) o->end_phase(p.kind, snap);
    if (p.kind == PhaseKind::settle && !opt.out_dir.empty()) save_pile(opt.out_dir + "/pile.bin", s, sim, st.fill, rng);
    if (p.kind == PhaseKind::transient) pr.done("outlet open, transient discarded");
  }

  RunOutcome out;
  Results& r = out.results;
  r = results_header(s, sim.engine_name(), opt.threads);
  r.grains = sim.grain_count();
  r.fill = st.fill;
  r.t_s = st.t_s;
  for (const auto& o : observers) {
    Measurement m;
    o->write(m);
    if (!is_empty(m)) r.measurements[o->name()] = std::move(m);
  }
  if (files) r.snapshots = files->files();
  sim.snapshot(out.final_state);
  for (auto g : out.final_state.generation) r.timing.recycled += g;
  if (!hopper && out.final_state.size() <= 100) r.final_grains = final_grains(out.final_state);
  r.timing.steps = sim.step() - step0;
  r.timing.wall_s = elapsed(wall0);
  r.timing.measured_wall_s = cur.measured_wall_s;
  r.timing.measured_sim_s = cur.measured_sim_s;
  r.timing.particle_steps_per_s =
      cur.measured_wall_s > 0 ? double(cur.measured_steps) * double(sim.grain_count()) / cur.measured_wall_s : 0;
  if (hopper && !opt.fill_only) {
    const Estimate& f = r.outlet_flow();
    pr.done(r.value("outlet_flow", "clogged") > 0
                ? std::string("CLOGGED: no grain left through the outlet in the measured time")
                : fmt::format("flow rate {:.1f} +- {:.1f} m_S/s ({})", f.mean, f.stderr_,
                              f.steady ? "steady" : "NOT steady"));
  } else if (!hopper) {
    pr.done("done");
  }
  return out;
}

}  // namespace hopper
