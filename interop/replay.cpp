#include "interop/replay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <optional>

#include "core/input_error.hpp"
#include "core/material.hpp"
#include "measure/observers.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"

namespace hopper {
namespace {

// A recorded run as the run loop's engine (run/run.hpp run_phases): each advance is the
// next dump, checked to be the next sample; with none left it does not advance, which
// ends the run. What observers may ask of an engine is answered from the current dump.
class ReplayedRun final : public Simulator {
 public:
  ReplayedRun(const Scene& s, std::vector<std::string> files)
      : s_(s), files_(std::move(files)),
        every_(std::max<std::int64_t>(1, std::llround(s.run.sample_interval_s / s.time.dt_s))) {
    snap_ = snapshot_from_dump(s_, read_lammps_dump(files_[0]), nullptr);
    step0_ = std::int64_t(snap_.step);
  }
  std::int64_t first_step() const { return step0_; }
  std::int64_t every() const { return every_; }
  // The next dump, checked against the current one, or nothing when none is left; no
  // dump but the one `steps` after the current may come next (0: any later sample).
  std::optional<Snapshot> next_dump(std::int64_t steps) {
    if (next_ >= files_.size()) return std::nullopt;
    const LammpsDumpFrame f = read_lammps_dump(files_[next_++]);
    file_ = f.file;
    const std::int64_t at = std::int64_t(snap_.step);
    if ((f.step - step0_) % every_ != 0 || f.step <= at)
      throw InputError(fmt::format("{}: step {} is not a sample after step {}: dumps must come every {} steps "
                                   "(run.sample_interval_s / time.dt_s) from the first, {}",
                                   f.file, f.step, at, every_, files_[0]));
    if (steps > 0 && f.step != at + steps)
      throw InputError(fmt::format("{}: step {}: the dump of step {} is missing (dumps must come every {} steps "
                                   "from the first, {})",
                                   f.file, f.step, at + steps, every_, files_[0]));
    return snapshot_from_dump(s_, f, &snap_);
  }
  const std::string& file() const { return file_; }  // the dump last read
  const Snapshot& current() const { return snap_; }

  std::string engine_name() const override { return "lammps"; }
  void add_grains(std::span<const GrainSpec>) override { refuse("add grains"); }
  void remove_grains(std::span<const std::uint32_t>, RemoveMode) override { refuse("remove grains"); }
  void kick_grains(std::span<const GrainKick>) override { refuse("kick grains"); }
  void set_outlet_open(bool) override {}
  void set_contact_material(double, double, double) override {}  // recorded: the dumps are what they are
  void advance(double dt) override {
    if (auto next = next_dump(std::llround(dt / s_.time.dt_s))) snap_ = std::move(*next);
  }
  double time_step() const override { return s_.time.dt_s; }
  void snapshot(Snapshot& out) const override { out = snap_; }
  double time() const override { return snap_.time_s; }
  std::uint64_t step() const override { return snap_.step; }
  std::size_t grain_count() const override { return snap_.size(); }
  double max_grain_top() const override {
    double t = -HUGE_VAL;
    for (std::size_t k = 0; k < snap_.size(); ++k) t = std::max(t, snap_.y[k] + snap_.radius[k]);
    return t;
  }
  void save_state(std::ostream&) const override { refuse("save state"); }
  void load_state(std::istream&) override { refuse("load state"); }

 private:
  [[noreturn]] static void refuse(const char* what) {
    throw std::logic_error(fmt::format("a replayed run cannot {}", what));
  }
  const Scene& s_;
  std::vector<std::string> files_;
  std::size_t next_ = 1;
  std::int64_t every_, step0_ = 0;
  std::string file_;
  Snapshot snap_;
};

// The settled pile the run started from: the first dump.
FillInfo fill_of(const Snapshot& snap, const std::string& pile_from) {
  FillInfo fill;
  double m_big = 0, m_all = 0, top = 0;
  for (std::size_t k = 0; k < snap.size(); ++k) {
    (snap.species[k] ? fill.n_big : fill.n_small) += 1;
    m_all += snap.mass[k], m_big += snap.species[k] ? snap.mass[k] : 0;
    top = std::max(top, snap.y[k] + snap.radius[k]);
  }
  fill.mass_fraction_big = m_all > 0 ? m_big / m_all : 0;
  fill.pile_top_m = top, fill.settled = true, fill.pile_from = pile_from;
  return fill;
}

}  // namespace

Snapshot snapshot_from_dump(const Scene& s, const LammpsDumpFrame& f, const Snapshot* prev) {
  const std::size_t n = f.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return f.id[a] < f.id[b]; });
  for (std::size_t k = 1; k < n; ++k)
    if (f.id[order[k]] == f.id[order[k - 1]])
      throw InputError(fmt::format("{}: atom id {} appears twice", f.file, f.id[order[k]]));
  if (prev && prev->size() != n)
    throw InputError(fmt::format("{}: {} atoms, the previous dump has {} (grains lost or added)", f.file, n,
                                 prev->size()));
  const double r_small = s.small_radius(), r_big = 0.5 * s.big_diameter();
  const double tol = 1e-6 * r_small, H = s.hopper.height_m, g = s.gravity.effective();
  Snapshot out;
  out.resize(n);
  out.step = std::uint64_t(f.step);
  out.time_s = f.time_s ? *f.time_s : double(f.step) * s.time.dt_s;
  out.outlet_open = true;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = order[k];
    out.id[k] = std::uint32_t(k);
    const double r = f.radius[j];
    const bool big = std::abs(r - r_big) < std::abs(r - r_small);
    if (std::abs(r - (big ? r_big : r_small)) > tol)
      throw InputError(fmt::format("{}: atom {}: radius {:.9g} m is neither the scene's small ({:.9g}) nor big "
                                   "({:.9g}) grain",
                                   f.file, f.id[j], r, r_small, r_big));
    out.species[k] = big && s.grains.size_ratio != 1.0 ? 1 : 0;
    out.x[k] = f.x[j], out.y[k] = f.y[j], out.vx[k] = f.vx[j], out.vy[k] = f.vy[j];
    out.omega[k] = f.omegaz.empty() ? 0.0 : f.omegaz[j];
    out.radius[k] = r;
    out.mass[k] = disk_mass(s, r);
    out.active[k] = 1;
    out.f_grain_sum[k] = NAN, out.n_grain_contacts[k] = 0;  // a dump has no per-contact forces
    if (f.fx.empty()) {
      out.fx[k] = out.fy[k] = out.f_sum[k] = NAN;
    } else {  // LAMMPS's f holds gravity too (fix gravity adds m g to it)
      out.fx[k] = f.fx[j], out.fy[k] = f.fy[j] + out.mass[k] * g;
      out.f_sum[k] = std::hypot(out.fx[k], out.fy[k]);
    }
    out.generation[k] = 0;
    if (prev) {
      if (prev->radius[k] != r)
        throw InputError(fmt::format("{}: atom {} has radius {:g} m, {:g} m in the previous dump (ids are not "
                                     "consistent across the dumps)",
                                     f.file, f.id[j], r, prev->radius[k]));
      // Periodic y: out through the bottom, in at the top (a jump up by about H).
      out.generation[k] = prev->generation[k] + (out.y[k] - prev->y[k] > 0.5 * H ? 1 : 0);
    }
  }
  return out;
}

ReplayInfo lammps_replay_info(const std::string& dump_dir) {
  namespace fs = std::filesystem;
  ReplayInfo info;
  for (const fs::path& p : {fs::path(dump_dir) / "log.lammps", fs::path(dump_dir).parent_path() / "log.lammps"}) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    const LammpsLogInfo log = read_lammps_log(p.string());
    info.version = log.version.empty() ? "unknown" : "LAMMPS " + log.version;
    info.loop_wall_s = log.loop_s;
    break;
  }
  if (info.version.empty()) info.version = "LAMMPS (no log.lammps found)";
  return info;
}

Results replay_dumps(const Scene& scene, const std::string& dump_dir, const ReplayInfo& info,
                     const std::string& out_dir) {
  if (scene.kind != SceneKind::hopper) throw InputError("import: needs a hopper scene");
  Scene s = scene;
  s.run.target_rel_error = 0, s.run.max_transient_s = 0;  // a finished run cannot be stopped early
  const auto files = list_lammps_dumps(dump_dir);
  if (files.size() < 2) throw InputError(dump_dir + ": one dump only; a run needs the opening and samples after it");
  const std::int64_t n_tr = std::llround(s.run.transient_s / s.run.sample_interval_s);
  const std::int64_t n_me = std::llround(s.run.duration_s / s.run.sample_interval_s);

  // The first dump is the opening; the loop of our runs measures the rest.
  ReplayedRun sim(s, files);
  auto observers = make_observers(s, out_dir);
  for (auto& o : observers) o->bind(observers);
  RunState st;
  st.observers = &observers;
  st.fill = fill_of(sim.current(), info.pile_from);
  st.phases = {{PhaseKind::open, 0}};
  if (n_tr > 0) st.phases.push_back({PhaseKind::transient, n_tr});
  st.phases.push_back({PhaseKind::measure, n_me});
  LoopIo io;
  io.refuse_actions = [&](const Actions& act) {
    if (!act.remove.empty() || !act.kick.empty() || act.insert_transient_s > 0)
      fmt::print(stderr, "import: {}: an observer asked for an action ({}); a finished run cannot be edited\n",
                 sim.file(), act.why);
  };
  Rng rng(s.seed);
  Progress quiet(false);
  run_phases(s, sim, st, rng, quiet, io);
  if (sim.next_dump(0))
    fmt::print(stderr, "import: {}: after the planned {} samples, ignored (and every later dump)\n", sim.file(),
               n_tr + n_me);

  const std::int64_t step0 = sim.first_step(), every = sim.every(), measured = std::int64_t(st.t_s.size());
  if (measured == 0)
    throw InputError(fmt::format("{}: no measured sample: the dumps end at step {}, the transient ({} samples of {} "
                                 "steps) at step {}",
                                 dump_dir, sim.step(), n_tr, every, step0 + n_tr * every));
  if (measured < n_me)
    fmt::print(stderr, "import: {}: {} of the {} planned measured samples (the LAMMPS run ended early?)\n", dump_dir,
               measured, n_me);
  // Measured by this build, run by another code: its engine and version, no build of ours;
  // the fill hash of the DEM pile the deck was exported from.
  Results r = results_header(scene, engine_name(Engine::dem), 1);
  r.engine = info.engine, r.version = info.version, r.build.clear();
  r.fill = st.fill;
  r.t_s = st.t_s;
  r.grains = sim.grain_count();
  collect_measurements(observers, r);
  Snapshot last;
  sim.snapshot(last);
  for (auto gen : last.generation) r.timing.recycled += gen;
  r.timing.steps = last.step - std::uint64_t(step0);
  r.timing.measured_sim_s = double(measured) * double(every) * s.time.dt_s;
  r.timing.wall_s = info.loop_wall_s;
  if (info.loop_wall_s > 0) {
    r.timing.particle_steps_per_s = double(r.timing.steps) * double(last.size()) / info.loop_wall_s;
    r.timing.measured_wall_s = info.loop_wall_s * r.timing.measured_sim_s / (double(r.timing.steps) * s.time.dt_s);
  }
  return r;
}

}  // namespace hopper
