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
#include "run/fill_material.hpp"
#include "run/pour.hpp"
#include "run/progress.hpp"
#include "run/reduction_note.hpp"
#include "run/run.hpp"
#include "run/snapshot_files.hpp"
#include "version.hpp"

namespace hopper {
namespace {

double elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

// The phases of one run, in order, over one engine (or one recorded run): run_phases().
class Loop {
 public:
  Loop(const Scene& s, Simulator& sim, RunState& st, Rng& rng, Progress& pr, const LoopIo& io)
      : s_(s), sim_(sim), st_(st), obs_(*st.observers), rng_(rng), pr_(pr), io_(io),
        dt_sample_(s.run.sample_interval_s), every_(s.output.checkpoint_interval_s),
        sample_steps_(std::llround(dt_sample_ / sim.time_step())), next_ckpt_(sim.time() + every_) {}

  void run() {
    Cursor& cur = st_.cursor;
    bool started = io_.resumed;  // a resumed run is inside its current phase
    for (; cur.phase < st_.phases.size() && !ended_; ++cur.phase, cur.k = 0, started = false) {
      const Phase p = st_.phases[cur.phase];  // a copy: observers may insert phases
      if (!started) {
        // physics.md §5: the fill's contact material for the pour and the settle, the scene's from
        // the outlet's opening on (after a fill just made or a pile loaded: run/fill_material.hpp).
        if (p.kind == PhaseKind::pour && fill_material_differs(s_)) use_material(sim_, fill_material(s_));
        if (p.kind == PhaseKind::open) use_material(sim_, scene_material(s_));
        if (p.kind == PhaseKind::open) sim_.set_outlet_open(true), next_ckpt_ = sim_.time() + every_;
        sim_.snapshot(snap_);
        for (auto& o : obs_) o->begin_phase(p.kind, snap_);
      }
      if (p.kind == PhaseKind::pour) pour(s_, sim_, rng_, pr_, st_.fill);
      if (p.kind == PhaseKind::settle) settle(s_, sim_, pr_, st_.fill);
      if (is_sampled(p.kind))
        pr_.phase(phase_name(p.kind), sim_.time(), sim_.time() + double(p.samples - cur.k) * dt_sample_, sim_.step());
      while (cur.k < p.samples && !ended_) step_sample(p);
      sim_.snapshot(snap_);
      for (auto& o : obs_) o->end_phase(p.kind, snap_);
      if (p.kind == PhaseKind::settle && !io_.pile_out.empty()) save_pile(io_.pile_out, s_, sim_, st_.fill, rng_);
      if (p.kind == PhaseKind::transient) pr_.done("outlet open, transient discarded");
    }
  }

 private:
  // Advances toward the end of the current sample (a signal may stop it between two
  // steps), measures the sample once it is whole, checkpoints when due.
  void step_sample(const Phase& p) {
    Cursor& cur = st_.cursor;
    const auto w0 = std::chrono::steady_clock::now();
    const std::uint64_t st0 = sim_.step();
    if (cur.sample_end_step == 0) cur.sample_end_step = sim_.step() + sample_steps_, cur.sample_start_s = sim_.time();
    sim_.advance(double(cur.sample_end_step - sim_.step()) * sim_.time_step());
    const bool stop = io_.stop && *io_.stop;
    // An engine always advances unless stopped; a recorded run (a replay) that does not
    // has no snapshot left: the run ends with this phase.
    if (!stop && sim_.step() == st0) {
      ended_ = true;
      return;
    }
    if (sim_.step() >= cur.sample_end_step) measure_sample(p, w0, st0);
    if (!io_.checkpoint.empty() && (stop || (every_ > 0 && sim_.time() >= next_ckpt_ - 1e-12))) {
      save_checkpoint(io_.checkpoint, s_, sim_, st_, rng_);
      next_ckpt_ = sim_.time() + every_;
    }
    if (stop)
      throw Interrupted(fmt::format("interrupted at t = {:.6g} s; checkpoint written to {} (continue with "
                                    "--resume)",
                                    sim_.time(), io_.checkpoint.empty() ? "nowhere (no output folder)" : io_.checkpoint));
  }

  // A whole sample: every observer measures it, then the loop does what they ask.
  void measure_sample(const Phase& p, std::chrono::steady_clock::time_point w0, std::uint64_t st0) {
    Cursor& cur = st_.cursor;
    cur.sample_end_step = 0;
    sim_.snapshot(snap_);
    const Sample smp{snap_, p.kind, sim_.time() - cur.sample_start_s, sim_, cur.k, p.samples};
    Actions act;
    for (auto& o : obs_) o->observe(smp, act);
    if (is_measured(p.kind)) {
      st_.t_s.push_back(sim_.time());
      cur.measured_wall_s += elapsed(w0), cur.measured_steps += sim_.step() - st0;
      cur.measured_sim_s += smp.dt_s;
    }
    ++cur.k;
    if (io_.refuse_actions) {  // a recorded run: nothing to edit, stop or extend
      io_.refuse_actions(act);
      return;
    }
    apply_edits(sim_, act, snap_, obs_);
    if (act.insert_transient_s > 0) {  // a transient, then the rest of this phase
      std::vector<Phase> next = {{PhaseKind::transient, std::llround(act.insert_transient_s / dt_sample_)}};
      if (cur.k < p.samples) next.push_back({p.kind, p.samples - cur.k});
      st_.phases.insert(st_.phases.begin() + std::ptrdiff_t(cur.phase) + 1, next.begin(), next.end());
    }
    if (act.stop_phase || act.insert_transient_s > 0) cur.k = p.samples;
    pr_.update(sim_.time(), sim_.step(), act.why);
  }

  const Scene& s_;
  Simulator& sim_;
  RunState& st_;
  std::vector<std::unique_ptr<Observer>>& obs_;
  Rng& rng_;
  Progress& pr_;
  const LoopIo& io_;
  const double dt_sample_, every_;
  const std::int64_t sample_steps_;
  double next_ckpt_;
  bool ended_ = false;
  Snapshot snap_;
};

// The scene's observers, the caller's extra ones, then the snapshot files when asked
// (`files`: null when none), bound to each other.
std::vector<std::unique_ptr<Observer>> run_observers(const Scene& s, const RunOptions& opt, SnapshotFiles*& files) {
  auto observers = make_observers(s, opt.out_dir);
  if (opt.extra_observers)
    for (auto& o : opt.extra_observers(s)) observers.push_back(std::move(o));
  files = nullptr;
  if (!opt.out_dir.empty() && opt.write_snapshots &&
      (s.output.snapshot_interval_s > 0 || s.output.dense_window_on())) {
    auto f = std::make_unique<SnapshotFiles>(s, opt.out_dir);
    files = f.get();
    observers.push_back(std::move(f));
  }
  for (auto& o : observers) o->bind(observers);
  return observers;
}

// The results of a finished run: header, measurements, timing; the run's last line.
void finish_results(const Scene& s, Simulator& sim, const RunOptions& opt, const RunState& st,
                    const SnapshotFiles* files, std::uint64_t step0, double wall_s, Progress& pr, RunOutcome& out) {
  const bool hopper = s.kind == SceneKind::hopper;
  const Cursor& cur = st.cursor;
  Results& r = out.results;
  r = results_header(s, sim.engine_name(), opt.threads);
  r.grains = sim.grain_count();
  r.threads_used = sim.threads_used();
  r.fill = st.fill;
  r.t_s = st.t_s;
  collect_measurements(*st.observers, r);
  if (files) r.snapshots = files->files();
  sim.snapshot(out.final_state);
  for (auto g : out.final_state.generation) r.timing.recycled += g;
  if (!hopper && out.final_state.size() <= 100) r.final_grains = final_grains(out.final_state);
  r.timing.steps = sim.step() - step0;
  r.timing.wall_s = wall_s;
  r.timing.measured_wall_s = cur.measured_wall_s;
  r.timing.measured_sim_s = cur.measured_sim_s;
  r.timing.particle_steps_per_s =
      cur.measured_wall_s > 0 ? double(cur.measured_steps) * double(sim.grain_count()) / cur.measured_wall_s : 0;
  if (hopper && !opt.fill_only) {
    if (window_too_short_for_clog(s, r))
      fmt::print(stderr, "warning: {}: the measured window ({:.3g} s) is shorter than the clog interval "
                         "clog.interval_tau x tau = {:.3g} s: a clog cannot be detected; measure longer "
                         "(run.duration_s) for a flow verdict\n",
                 s.source, r.timing.measured_sim_s, clog_interval_s(s));
    pr.done(flow_verdict(s, r));
  } else if (!hopper) {
    pr.done("done");
  }
}

}  // namespace

Results results_header(const Scene& s, std::string_view engine, int threads) {
  Results r;
  r.engine = engine, r.version = kVersion, r.git = kGitDescribe, r.build = kBuild, r.seed = s.seed, r.threads = threads;
  const std::string canon = canonical_toml(s);
  r.hopper = s.kind == SceneKind::hopper;
  r.scene = {s.source, r.hopper ? "hopper" : "free", sha256_hex(canon), fill_hash(s, engine), canon};
  if (s.reduction) r.reduction = reduction_info(*s.reduction);
  for (const auto& q : derived_quantities(s)) r.derived.push_back({q.name, q.value, q.unit});
  return r;
}

void collect_measurements(const std::vector<std::unique_ptr<Observer>>& observers, Results& r) {
  for (const auto& o : observers) {
    Measurement m;
    o->write(m);
    if (!is_empty(m)) r.measurements[o->name()] = std::move(m);
  }
  // One clog verdict: outlet_flow alone sees only a window with no outflow at all; a run the
  // clogging observer saw end blocked (an arch at rest for the clog interval) clogged too.
  const auto c = r.measurements.find("clogging"), o = r.measurements.find("outlet_flow");
  if (c != r.measurements.end() && o != r.measurements.end() && c->second.values.count("clogged_at_end") &&
      c->second.values.at("clogged_at_end") > 0) {
    o->second.values["clogged"] = 1;
    if (auto e = o->second.estimates.find("flow_rate"); e != o->second.estimates.end()) e->second.steady = false;
  }
}

double clog_interval_s(const Scene& s) {
  return s.clog.interval_tau * std::sqrt(s.grains.small_diameter_m / s.gravity.effective());
}

bool window_too_short_for_clog(const Scene& s, const Results& r) {
  return r.timing.measured_sim_s < clog_interval_s(s);
}

std::string flow_verdict(const Scene& s, const Results& r) {
  const Estimate& f = r.outlet_flow();
  const auto v = [&](const char* key) { return r.value("clogging", key); };
  if (s.clog.unclog != Scene::Unclog::none && r.measurements.count("clogging")) {  // an avalanche study
    const double n = v("avalanches");
    if (!(n > 0) || !std::isfinite(v("mean_size")))
      return fmt::format("{:.0f} avalanches completed: none to average (outlet flow rate {:.2f} +- {:.2f} m_S/s)",
                         std::isfinite(n) ? n : 0.0, f.mean, f.stderr_);
    // A t interval reaching below one grain is cut there (measure/avalanche_stats.hpp): said so.
    return fmt::format("{:.0f} avalanches, <s> = {:.4g} grains (95 % CI [{:.4g}, {:.4g}]{}), clogging probability per "
                       "grain {:.3g} (95 % CI [{:.3g}, {:.3g}])",
                       n, v("mean_size"), v("mean_size_ci_lower"), v("mean_size_ci_upper"),
                       v("mean_size_ci_clamped") > 0 ? ", lower end cut at 1 grain: the t interval reached below" : "",
                       v("clog_probability_per_grain"), v("clog_probability_per_grain_lower"),
                       v("clog_probability_per_grain_upper"));
  }
  if (r.value("outlet_flow", "clogged") > 0)
    return r.value("outlet_flow", "mass_out_kg") > 0
               ? fmt::format("CLOGGED (an arch blocked the outlet at the end; flow rate before it {:.2f} +- {:.2f} "
                             "m_S/s)",
                             f.mean, f.stderr_)
               : std::string("CLOGGED (no grain left in the measured time)");
  const std::string rate = fmt::format("outlet flow rate {:.2f} +- {:.2f} m_S/s", f.mean, f.stderr_);
  if (window_too_short_for_clog(s, r))
    return fmt::format("{} (measured {:.3g} s < clog interval {:.3g} s: too short to detect a clog)", rate,
                       r.timing.measured_sim_s, clog_interval_s(s));
  return fmt::format("{} ({})", rate, f.steady ? "steady" : "NOT steady: the halves differ beyond their errors");
}

void require_stable(const Scene& s) {
  const auto st = stability(s);
  if (st.ok) return;
  if (!s.time.allow_unstable) throw SceneError(st.message);
  fmt::print(stderr, "warning: {}: time.dt_s = {:g} s exceeds the stability limit {:.4g} s; running anyway "
                     "(time.allow_unstable = true), blow-up detection on\n",
             s.source, s.time.dt_s, st.dt_limit_s);
}

void run_phases(const Scene& s, Simulator& sim, RunState& st, Rng& rng, Progress& pr, const LoopIo& io) {
  Loop(s, sim, st, rng, pr, io).run();
}

RunOutcome run_scene(const Scene& s, Simulator& sim, const RunOptions& opt) {
  require_stable(s);
  Progress pr(opt.progress);
  const auto wall0 = std::chrono::steady_clock::now();
  const std::uint64_t step0 = sim.step();
  sim.set_stop_flag(opt.stop);
  Rng rng(s.seed);
  SnapshotFiles* files = nullptr;
  auto observers = run_observers(s, opt, files);
  RunState st;
  st.observers = &observers;
  LoopIo io;
  io.checkpoint = opt.out_dir.empty() ? "" : opt.out_dir + "/checkpoint.bin";
  io.pile_out = opt.out_dir.empty() ? "" : opt.out_dir + "/pile.bin";
  io.stop = opt.stop;
  io.resumed = opt.resume;
  if (opt.resume) {
    if (io.checkpoint.empty()) throw SceneError("--resume needs an output folder");
    load_checkpoint(io.checkpoint, s, sim, st, rng);
  } else {
    if (s.kind == SceneKind::hopper && !opt.pile_in.empty())
    {
      st.fill = load_pile(opt.pile_in, s, sim, rng, opt.pile_any_fill);
      if (!st.fill.settled) require_settled(s, st.fill);  // a pile saved with settle.allow_unsettled
    }
    st.phases = plan_phases(s, !opt.pile_in.empty(), opt.fill_only);
  }
  run_phases(s, sim, st, rng, pr, io);
  RunOutcome out;
  finish_results(s, sim, opt, st, files, step0, elapsed(wall0), pr, out);
  return out;
}

}  // namespace hopper
