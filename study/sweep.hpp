// The one sweep runner: a list of runs (override sets of one base scene) executed as
// `hopper run` processes, `jobs` at a time, each into its own ordinary run directory.
// Runs that share a fill (same engine and fill hash: everything but the outlet, [run],
// [output]) share one settled pile, made once by `hopper fill` under OUT/piles/. An
// interrupted sweep resumes: finished runs (results.json) are read, not rerun;
// interrupted ones continue with --resume. Runs start longest first by estimated cost,
// each run from a shared pile once that pile is made (study/sweep_order.hpp). The trade
// study, `hopper sweep` and the clogging studies all run through it.
#pragma once
#include <csignal>
#include <string>
#include <vector>

#include "io/results_record.hpp"

namespace hopper {

struct SweepRow {
  std::string name;                    // its run directory under the sweep's folder
  std::string engine = "dem";
  std::vector<std::string> overrides;  // --set style, applied after the sweep's base
  bool snapshots = false;              // write snapshot files
  std::string pile;                    // "": the shared pile of its fill; else start from this file
  bool pile_any_fill = false;          // accept a pile of another time step or material
  // Replicas (study/replica_seeds.hpp): the point this run is a pile of ("" : the run is
  // its own point, named like the run) and which replica it is.
  std::string point;
  int replica = 0;
};

struct SweepOptions {
  std::string scene_path;
  std::vector<std::string> base;  // overrides for every row
  std::string out_dir;
  int jobs = 1;                   // runs at once (processes)
  int threads = 1;                // threads per run
  bool progress = false;
  std::string exe;                // the hopper binary; "" = this process's own
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct SweepRun {
  SweepRow row;
  std::string dir;
  bool ok = false, reused = false;  // reused: finished before this call
  int exit_code = -1;
  std::string error;                // the last lines of its log when it failed
  double wall_s = 0;
  Results results;
};

// What a sweep runs, as `hopper` argument lists: the piles (`fill`) first, then the runs
// (`run`, without --resume: the caller adds it when DIR/checkpoint.bin exists). It
// creates nothing. The same plan is executed here, or written
// out for GNU parallel or Slurm (sweep_emit.hpp).
struct SweepCommand {
  std::vector<std::string> args;
  std::string dir;        // the run directory, or the pile's folder
  std::size_t row = 0;    // index into the rows (runs only)
  double cost = 0;        // estimated particle-steps (run/derived.hpp estimated_cost): a run
                          // from a pile without the pour, a pile the pour and settle alone
};
// piles and commands are in the order they are started (study/sweep_order.hpp): piles
// first, the one the costliest runs wait for first, then the runs longest first by
// estimated cost, ties in row order. Only when a run starts depends on it, never its results.
struct SweepPlan {
  std::vector<SweepRun> runs;           // one per row, in row order, with its dir and pile
  std::vector<SweepCommand> piles, commands;
};
SweepPlan plan_sweep(const SweepOptions& o, const std::vector<SweepRow>& rows);

// The shared pile a row without its own `pile` starts from.
std::string shared_pile_path(const SweepOptions& o, const SweepRow& r);

// Throws InputError for a row whose scene is invalid (before anything runs), Interrupted
// when stopped (running runs are stopped with a checkpoint and resume next time).
std::vector<SweepRun> run_sweep(const SweepOptions& o, const std::vector<SweepRow>& rows);

}  // namespace hopper
