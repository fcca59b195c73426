// A sweep written out for other schedulers, on existing engines: the same plan as
// `hopper sweep` runs locally (sweep.hpp plan_sweep), as
// - GNU parallel job lists (piles.jobs, runs.jobs, one shell command a line, usable over
//   ssh with --sshloginfile on a shared file system) and run_parallel.sh;
// - a Slurm job array (piles.sbatch, runs.sbatch whose array index picks the line of
//   runs.jobs, merge.sbatch) chained by submit.sh: runs after the piles, merge after the runs.
// Each run line skips a finished run and resumes an interrupted one, so either can be
// resubmitted; the merge (`hopper sweep SWEEP --merge`) is the same whichever ran them.
#pragma once
#include <string>
#include <vector>

#include "study/sweep.hpp"
#include "study/sweep_file.hpp"

namespace hopper {

// Writes the files into o.out_dir; returns what to type next.
std::string emit_parallel(const SweepFile& f, const SweepOptions& o, const SweepPlan& plan);
std::string emit_slurm(const SweepFile& f, const SweepOptions& o, const SweepPlan& plan);

}  // namespace hopper
