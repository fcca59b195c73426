// `hopper tradeoff`: the same scene at a ladder of cheaper settings; for each the cost
// (wall seconds per simulated second of discharge) and the error against the most
// accurate setting (flow rate and bulk packing with error bars; restitution and energy
// drift of a two-grain collision at that setting), and the Pareto front (issue 4).
#pragma once
#include <csignal>
#include <string>
#include <vector>

#include "run/engines.hpp"

namespace hopper {

struct TradeSetting {
  std::string name;
  Engine engine = Engine::dem;
  std::vector<std::string> overrides;  // --set style
  std::string note;
  bool reuse_pile = false;  // start from the reference row's settled pile (same grains)
  bool snapshots = false;   // write snapshot files (their cost is what the row shows)
  bool informational = false;  // another physics or extra output: shown, not ranked
};

struct TradeRow {
  TradeSetting setting;
  bool ok = false;
  std::string error;                   // why it failed (refused, blew up)
  double wall_per_sim_s = 0;           // cost of the measured phase
  double total_wall_s = 0;             // the run: transient + measure (the pile is made once, shared)
  double flow = 0, flow_err = 0;       // m_S/s
  double packing = 0;                  // settled bulk packing
  double flow_dev = 0, flow_dev_err = 0, packing_dev = 0;  // against the reference
  double restitution = 0, energy_drift = 0;                // two-grain probe
  double dt_fraction_rayleigh = 0;
  bool pareto = false;
};

struct LadderOptions {
  std::vector<double> dt_fractions = {0.02, 0.05, 0.1, 0.2, 0.4};  // of the Rayleigh time, plus the scene's own
  bool snapshot_row = true;
};

// The default ladder for a scene (reference first: the smallest time step).
std::vector<TradeSetting> default_ladder(const std::string& scene_path, const std::vector<std::string>& base,
                                         const LadderOptions& lo = {});

// `pile`: the reference's settled pile (else the reference row pours its own). The rows
// run one at a time through the sweep runner (study/sweep.hpp), into OUT/run_NN.
std::vector<TradeRow> run_tradeoff(const std::string& scene_path, const std::vector<std::string>& base,
                                   const std::vector<TradeSetting>& ladder, const std::string& out_dir, int threads,
                                   bool progress, const std::string& pile = {},
                                   const volatile std::sig_atomic_t* stop = nullptr);

// Recomputes deviations, the Pareto front and the two-grain probes of a written study.
std::vector<TradeRow> recompute_tradeoff(const std::string& scene_path, const std::vector<std::string>& base,
                                         const std::string& out_dir);
void finish_rows(std::vector<TradeRow>& rows);

std::string tradeoff_markdown(const std::vector<TradeRow>& rows);
void write_tradeoff(const std::string& out_dir, const std::vector<TradeRow>& rows);

}  // namespace hopper
