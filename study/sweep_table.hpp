// The merged results of a sweep: one row per run (the scene keys that vary, the outlet
// and key-area flow rates with errors, steadiness, clogging, packing, H_c, cost) as
// table.json and table.csv, and the Beverloo fits (beverloo.json / .md) of every group
// of runs that differ only in the outlet size: per engine, X_B and gamma; Q is the
// outlet flow rate, d the mass-mean diameter, clogged or unsteady runs excluded and
// listed. The same merge serves local runs, GNU parallel and Slurm (`hopper sweep --merge`).
// The files' format, writer and reader: io/sweep_table_io.hpp and io/beverloo_io.hpp.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "measure/replica_stats.hpp"

#include "study/sweep.hpp"
#include "study/sweep_file.hpp"

namespace hopper {

// Reads each row's run directory (missing runs are listed as not done), writes the table
// and the fits into the sweep folder; returns the table as Markdown for the terminal.
// A sweep with replicas_target also gets each point's adaptive outcome (adaptive_decisions).
std::string merge_sweep(const SweepFile& f, const std::string& out_dir, const std::vector<SweepRun>& runs);

// Adaptive replicas: each point's decision (decide_replicas on its runs' replicas_quantity,
// the runs the table pools counting as replicas), by point name. The table's and the
// sweep loop's (study/adaptive_sweep.hpp) decisions are this one function's.
std::map<std::string, ReplicaDecision> adaptive_decisions(const SweepFile& f, const std::string& out_dir,
                                                          const std::vector<SweepRun>& runs);

}  // namespace hopper
