// Adaptive replicas (`replicas_target` in a sweep file, physics.md §6.11): the sweep runs
// with `replicas` piles per point; every point whose pooled relative error of
// `replicas_quantity` is above the target and that has made fewer than `replicas_max` runs
// gets ONE more replica (the next seed, so replica r is the pile of a fixed-N sweep's
// replica r), and the sweep loop runs again (finished runs are read, not rerun), until every
// point stops: on the target (>= 3 replicas), at the cap, or with a run not done. Points end
// with different N. A clogged or unsteady run is not a replica of N but is a run of the cap.
// Resumable: a second call replays the same decisions on the runs that exist, so an
// interrupted sweep ends with the table of an uninterrupted one. Emitted job lists cannot
// be adaptive (app/cmd_sweep.cpp refuses --emit with a target).
#pragma once
#include <functional>
#include <vector>

#include "study/sweep.hpp"
#include "study/sweep_file.hpp"

namespace hopper {

// Runs (or, for --merge, reads) the rows it is given and returns their runs, in row order.
using SweepRunner = std::function<std::vector<SweepRun>(const std::vector<SweepRow>&)>;

// Throws InputError (naming the sweep file and the point) when replicas_quantity is
// key_area_flow and a point's scene has measure.key_area off: its target could never be met.
void check_replicas_quantity(const SweepFile& f);

// The final runs (every point's replicas); `rounds` (if given): how many times the runner ran.
std::vector<SweepRun> run_adaptive_sweep(const SweepFile& f, const SweepOptions& o, const SweepRunner& run,
                                         int* rounds = nullptr);

}  // namespace hopper
