// A sweep written out for other schedulers, on existing engines: the same plan as
// `hopper sweep` runs locally (sweep.hpp plan_sweep), into a folder that may be copied
// anywhere (a cluster's file system) before it runs:
// - input/scene.toml (the base scene resolved: every parameter, no `extends`) and
//   input/sweep.toml (the sweep file over it), so nothing outside the folder is read;
// - GNU parallel job lists (piles.jobs, runs.jobs, one shell command a line, usable over
//   ssh with --sshloginfile on a shared file system) and run_parallel.sh;
// - a Slurm job array (piles.sbatch, runs.sbatch whose array index picks the line of
//   runs.jobs, merge.sbatch) chained by submit.sh: runs after the piles, merge after the runs.
// Every path in them is relative to the folder (HOPPER_WORK, default: where submit.sh or
// run_parallel.sh lies; the jobs cd into it); the binary is HOPPER (default: the one that
// emitted, since a checkpoint resumes bit-identically only in the build that wrote it).
// Each run line skips a finished run and resumes an interrupted one, so either can be
// resubmitted. A Slurm job is sent TERM ahead of its time limit (SlurmSettings): hopper
// checkpoints and exits 130, the task requeues itself and resumes. The merge
// (`hopper sweep input/sweep.toml --out . --merge`) is the same whichever ran them.
#pragma once
#include <string>

#include "study/sweep.hpp"
#include "study/sweep_file.hpp"

namespace hopper {

// Writes the files into o.out_dir; returns what to type next.
std::string emit_parallel(const SweepFile& f, const SweepOptions& o);
std::string emit_slurm(const SweepFile& f, const SweepOptions& o);

}  // namespace hopper
