// Two studies compared row by row: sweep folders (`hopper sweep --out DIR`: table.json,
// read by io/sweep_table_io) or clogging studies (`hopper clog-study --out DIR`:
// clogging_study.json, read by io/clog_study_io). Run paths are resolved relative to the
// study file, so a committed or copied study compares with a new run of it. Rows are
// matched by name; a row in one study only is noted, not judged. When both sweeps hold
// beverloo.json (io/beverloo_io, the file the sweep merge writes), each fit group (engine,
// X_B, gamma, d) in both has its C and k compared by Welch's test in the normal limit (a
// fit's error has no block count), as metrics "beverloo.C" and "beverloo.k" of row
// "beverloo <group>". Sweeps with replicas (io/replica_pool_record.hpp): every point in
// both has its pooled Q and key-area Q compared with its pooled error ("point.flow_rate",
// "point.key_area_flow_rate" of row "point <name>"; the test says which error each side
// used), beside the runs' own comparisons, which are then information only (Metric::
// replica_of: a replica run's block error misses the pile scatter; its point's pooled metrics
// judge, and a note says so); sweeps of one pile per point have their runs judged as before,
// with a note that their errors are block errors.
#pragma once
#include <string>

#include "compare/metrics.hpp"

namespace hopper {

bool is_sweep_dir(const std::string& path);  // a directory with table.json or clogging_study.json

// Appends every matched row's metrics (Metric::row = the row name) and the Beverloo
// metrics to `out`. Throws InputError naming the file for a study file that is not of its
// format, or a row whose results cannot be read.
void compare_sweeps(const std::string& dir_a, const std::string& dir_b, Comparison& out);

}  // namespace hopper
