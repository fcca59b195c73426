// The protocol of one run (SPEC 5), above any engine: pour into the closed hopper,
// settle, save the settled pile, open the outlet, discard a transient, measure.
// Free scenes (explicit walls and grains) just run for run.duration_s.
#pragma once
#include <csignal>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "core/simulator.hpp"
#include "measure/stats.hpp"

namespace hopper {

// A run stopped by SIGINT/SIGTERM after writing its checkpoint.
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
};

struct FillInfo {
  std::int64_t n_small = 0, n_big = 0;
  double mass_fraction_big = 0;     // realized X_B
  double pour_time_s = 0, settle_time_s = 0;
  bool settled = false;
  double ke_per_grain = 0;          // at the end of settling, units of m_S g* d_S
  double pile_top_m = 0;            // highest grain top of the settled pile
  double bulk_packing = 0;          // away from walls, floor and free surface
  double bulk_region[4] = {0, 0, 0, 0};  // x0, y0, x1, y1 of that region, m
  std::string pile_from;            // the pile file this run started from, if any
};

struct RunResult {
  std::string engine;
  std::size_t grains = 0;
  FillInfo fill;
  std::vector<double> t_s;          // sample end times
  std::vector<double> flow_rate;    // outlet flow rate per sample, m_S per second
  std::vector<double> kinetic_energy_j;
  BlockEstimate flow;               // block-averaged flow rate over the measured time
  std::uint64_t steps = 0, recycled = 0;
  double wall_s = 0, measured_wall_s = 0, particle_steps_per_s = 0;
  std::vector<std::string> snapshots;
  Snapshot final_state;             // the grains at the end of the run
};

// A hash of what determines the settled pile (everything but the outlet, [run], [output]).
std::string fill_hash(const Scene& s, const std::string& engine);

// Throws SceneError when time.dt_s exceeds the stability limit (unless time.allow_unstable).
void require_stable(const Scene& s);

RunResult run_scene(const Scene& s, Simulator& sim, const RunOptions& opt);

}  // namespace hopper
