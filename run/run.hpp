// The protocol of one run (physics.md §5), above any engine: pour into the closed hopper,
// settle, save the settled pile, open the outlet, discard a transient, measure; free
// scenes (explicit walls and grains) just run. The run is a list of phases
// (phases.hpp) driven by one loop (run_loop.cpp) that feeds every observer.
#pragma once
#include <csignal>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.hpp"
#include "core/simulator.hpp"
#include "io/results_record.hpp"
#include "measure/observer.hpp"
#include "run/progress.hpp"
#include "run/state_files.hpp"

namespace hopper {

// A run stopped by SIGINT/SIGTERM (after writing its checkpoint where one makes sense).
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string out_dir;        // "" writes nothing (tests)
  int threads = 1;
  std::string pile_in;        // start from this settled pile instead of pouring
  bool pile_any_fill = false; // accept a pile of another time step or material (trade studies)
  bool fill_only = false;     // stop after writing the pile
  bool progress = false;      // progress on stderr
  bool write_snapshots = true;
  bool resume = false;                      // continue from out_dir/checkpoint.bin
  const volatile std::sig_atomic_t* stop = nullptr;  // set by a signal handler: checkpoint and stop
  // Observers after the scene's own (tests): made at the start of every run, resumed ones too,
  // and checkpointed with the others, so a resumed run must make the same ones.
  std::function<std::vector<std::unique_ptr<Observer>>(const Scene&)> extra_observers;
};

struct RunOutcome {
  Results results;
  Snapshot final_state;  // the grains at the end of the run
};

// Throws SceneError when time.dt_s exceeds the stability limit (unless time.allow_unstable).
void require_stable(const Scene& s);

RunOutcome run_scene(const Scene& s, Simulator& sim, const RunOptions& opt);

// The loop itself, shared by run_scene and the replay of recorded snapshots
// (interop/replay.cpp): st.phases from st.cursor over `sim`, every sample to every observer
// of st.observers. A `sim` that stops advancing (a recorded run with no snapshot left) ends
// the run with the phase it is in.
struct LoopIo {
  std::string checkpoint;  // written every output.checkpoint_interval_s and when stopped ("": none)
  std::string pile_out;    // the settled pile, at the end of settle ("": none)
  const volatile std::sig_atomic_t* stop = nullptr;
  bool resumed = false;    // st comes from a checkpoint: the loop is inside its current phase
  // Set: what observers ask for after a sample is handed to it, not done (a recorded run
  // cannot be edited, stopped early or extended).
  std::function<void(const Actions&)> refuse_actions;
};
void run_phases(const Scene& s, Simulator& sim, RunState& st, Rng& rng, Progress& pr, const LoopIo& io);

// Who made the results, from what: engine, versions, seed, threads, the scene (its
// canonical TOML, hashes with the fill hash of `engine`) and its derived quantities.
Results results_header(const Scene& s, std::string_view engine, int threads);
// What every observer measured, into r.measurements (those that measured nothing left out),
// with one clog verdict: outlet_flow.clogged is set when clogging.clogged_at_end is.
void collect_measurements(const std::vector<std::unique_ptr<Observer>>& observers, Results& r);

// A hopper run's flow verdict, the end of its last line: the avalanches, <s> and the clogging
// probability per grain for an avalanche study (clog.unclog set); else CLOGGED, "too short to
// detect a clog" (measured window < the clog interval) or the flow rate, steady or not.
std::string flow_verdict(const Scene& s, const Results& r);
double clog_interval_s(const Scene& s);  // clog.interval_tau x tau, tau = sqrt(d_S / g*)
bool window_too_short_for_clog(const Scene& s, const Results& r);

}  // namespace hopper
