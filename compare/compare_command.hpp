// `hopper compare A B [--tolerances FILE] [--report DIR]`: two runs (results files or run
// directories) or two sweeps (directories with table.json), every shared metric judged
// against a tolerance set, a table on stdout, optionally a report directory.
//
// Default tolerances (the data folder's tolerance sets, core/resources.hpp): regression.toml when both
// sides share engine and scene sha256 (the same scene and seed: the same bits expected),
// dem_vs_box2d.toml when the engines differ, else timestep.toml (same engine, another
// scene: a time-step or resolution study). The command prints which one it used.
#pragma once
#include <string>

#include "compare/report.hpp"

namespace hopper {

struct CompareRequest {
  std::string a, b;
  std::string tolerances;  // "": the default set
  std::string report_dir;  // "": no report
};

// The tolerance file of a set name: DATA/NAME.toml, DATA the data folder's tolerances/
// (data_dir(), core/resources.hpp: installed share/hopper/tolerances or source data/tolerances).
std::string tolerance_file(const std::string& set_name);

// What --tolerances names: a bare NAME (no '/', no .toml, no such file here) is the set
// tolerance_file(NAME); anything else is a file path, as given.
std::string tolerance_path(const std::string& arg);

// Returns 0 (PASS) when metrics were judged and none failed, 1 (FAIL) when one did, 3
// (NOTHING JUDGED) when no rule judged any metric. Default tolerances: a golden side's own
// tolerances.toml (a folder holding it beside results.json, data/golden/two_grains/), else
// the provenance default above. Throws InputError
// (exit 2) for bad input: an unreadable or malformed results, table or tolerance file, a
// sweep against a run, nothing in common. Everything is read and checked before the
// report directory is made.
int run_compare(const CompareRequest& req, const PlotRunner& plots);

}  // namespace hopper
