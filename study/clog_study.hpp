// A clogging study (issue 11): runs that unclog by removing each arch and stop after N
// completed avalanches, over outlet sizes D/d (d: the mass-mean diameter X_B d_B +
// (1 - X_B) d_S), mixtures X_B and engines, through the one sweep runner (one settled
// pile per fill, resumable). Then, per engine and mixture, <s> against D/d with both
// laws of measure/avalanche_stats (power-law divergence, exp(a R^2)), written as
// OUT/clogging_study.json and .md.
#pragma once
#include <string>
#include <vector>

#include "study/sweep.hpp"

namespace hopper {

struct ClogStudy {
  std::vector<double> ratios = {2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5};  // D / d
  std::vector<double> mixtures = {0.0, 0.5};                         // X_B
  std::vector<std::string> engines = {"dem", "box2d"};
  std::int64_t avalanches = 30;  // per run (clog.avalanches)
  double cap_s = 60;             // run.duration_s: simulated seconds per run at most
};

// The rows (names "<engine>_xb<X_B>_r<D/d>"); the base overrides go before the user's.
std::vector<SweepRow> clog_study_rows(const ClogStudy& st, const std::string& scene_path,
                                      const std::vector<std::string>& base);
std::vector<std::string> clog_study_base(const ClogStudy& st);
// Runs the sweep and writes the summary; returns the summary's Markdown.
std::string run_clog_study(const ClogStudy& st, SweepOptions o);
// The summary of finished runs (run directories with results.json), written to out_dir.
std::string summarize_clog_study(const std::vector<SweepRun>& runs, const std::string& out_dir);

}  // namespace hopper
