// Two sweeps compared row by row. A sweep directory (`hopper sweep --out DIR`) holds
// table.json: an array of rows {"name", "dir", "results"} (results: the run's results.json;
// relative paths are taken from the sweep directory first, then as given; without
// "results", DIR/<dir>/results.json). Rows are matched by name; a row in one sweep only
// is noted, not judged. When both hold beverloo.json ({"C": {"value", "stderr"},
// "k": {"value", "stderr"}}, the fit of W = C rho g^1/2 (D - k d)^3/2 over the rows), C
// and k are compared by Welch's test in the normal limit (a fit's error has no block count).
#pragma once
#include <string>

#include "compare/metrics.hpp"

namespace hopper {

bool is_sweep_dir(const std::string& path);  // a directory with table.json

// Appends every matched row's metrics (Metric::row = the row name) and the Beverloo
// metrics "beverloo.C", "beverloo.k" to `out`. Throws InputError naming the file for a
// table.json that is not such an array, or a row whose results cannot be read.
void compare_sweeps(const std::string& dir_a, const std::string& dir_b, Comparison& out);

}  // namespace hopper
