// Sweep files (`hopper sweep SWEEP.toml`): a base scene and the runs to make of it, as
// the product of axes over any scene keys and/or explicit rows. Read into the rows of
// the one sweep runner (sweep.hpp). Every error names the file, the key and the limit.
//
//   scene = "../scenes/default.toml"      # relative to the sweep file
//   engines = ["dem", "box2d"]            # an axis over engines (default ["dem"])
//   jobs = 2                              # runs at once (default: the number of cores)
//   threads = 1                           # threads per run (default 1: best for sweeps)
//   replicas = 3                          # independent piles per point (default 1; --replicas)
//   replicas_target = 0.01                # adaptive: add piles until the pooled relative error
//   replicas_max = 8                      #   of replicas_quantity is at most the target, or the cap
//   replicas_quantity = "outlet_flow"     #   (outlet_flow or key_area_flow; --replicas-target/-max)
//   [set]                                 # overrides for every run
//   "run.duration_s" = 2.0
//   [axes]                                # every combination of these
//   "hopper.outlet_mm" = [10, 12, 14]
//   "grains.big_mass_fraction" = [0.0, 0.5, 1.0]
//   [[row]]                               # explicit runs, in addition to the product
//   name = "wide"
//   set = { "hopper.outlet_mm" = 24 }
//   [slurm]                               # for --emit slurm only: study/slurm_settings.hpp
//   time = "12:00:00"
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "study/slurm_settings.hpp"
#include "study/sweep.hpp"

namespace hopper {

struct SweepFile {
  std::string path, scene_path;    // scene_path resolved against the sweep file's folder
  std::vector<std::string> base;   // [set] as --set strings, then the command line's
  std::vector<std::string> cli_sets;  // the command line's --set alone (for the merge step)
  std::vector<SweepRow> rows;
  int jobs = 0, threads = 1;       // jobs 0: the number of cores
  // Piles per point, in [1, kMaxReplicas] (study/replica_seeds.hpp). With N >= 2 each row
  // of the axes and [[row]] is a point of N runs named POINT_r0 ... POINT_r<N-1>, replica r
  // with scene.seed = replica_seed(the point's seed, r); N = 1 is the sweep of before.
  int replicas = 1;
  // Adaptive replicas (replicas_target > 0): `replicas` is the start; a point gets one more
  // pile at a time while the pooled relative error of `quantity` exceeds the target and it
  // has made fewer than `max` runs (study/adaptive_sweep.hpp, physics.md §6.11). Rows are
  // then named POINT_rK even at N = 1. target 0: off, the sweep of fixed N.
  double replicas_target = 0;
  int replicas_max = 0;
  std::string replicas_quantity = "outlet_flow";
  bool adaptive() const { return replicas_target > 0; }
  // The points (the axes' and [[row]]'s rows, before replicas) and each one's seed.
  std::vector<SweepRow> points;
  std::vector<std::uint64_t> point_seeds;
  SlurmSettings slurm;             // [slurm], checked; the command line's flags go over it
};

// Throws InputError. `extra_base` (the command line's --set) applies after [set];
// `cli_replicas` (--replicas, -1: not given) over the file's `replicas`.
// `cli_target` / `cli_max` (--replicas-target / --replicas-max; NaN and -1: not given)
// over the file's replicas_target / replicas_max.
SweepFile read_sweep_file(const std::string& path, const std::vector<std::string>& extra_base = {},
                          int cli_replicas = -1, double cli_target = NAN, int cli_max = -1);

// The runs of the points with n[p] replicas each (n.size() == points.size()): replica r of a
// point is always the same pile (seed replica_seed(point seed, r)), whatever N.
std::vector<SweepRow> replica_rows(const SweepFile& f, const std::vector<int>& n);

// The quantities replicas_quantity names (the ones the table pools).
inline constexpr const char* kReplicaQuantities[] = {"outlet_flow", "key_area_flow"};

}  // namespace hopper
