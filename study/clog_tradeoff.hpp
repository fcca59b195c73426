// `hopper clog-tradeoff` (issue 21 point 5): the clogging counterpart of `hopper tradeoff`.
// Clogging studies need many avalanches, not accurate contacts, so the question is which
// softened Young's modulus (with its longer stable time step) or Box2D keeps <s> within its
// error. Each setting is one `hopper clog-study` into OUT/<setting> (dem_E<E as typed>,
// box2d), run one after the other and reused when rerun; the summary compares every
// setting's <s> and size distribution with the reference's (the first E) at the same X_B
// and D/d, and gives the cost per avalanche.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "io/clog_study_io.hpp"
#include "study/clog_study.hpp"
#include "study/sweep.hpp"

namespace hopper {

struct ClogTradeSetting {
  std::string name;    // its folder under OUT: dem_E<token> or box2d
  std::string engine = "dem";
  std::string token;   // --youngs as typed ("" for Box2D)
  double youngs_pa = 0, dt_s = 0;  // exact (the overrides print them to 6 digits)
  double dt_fraction_rayleigh = 0;  // stability() of the exact values (0 for Box2D)
  std::vector<std::string> overrides;  // applied after the user's
};

// The settings, reference first: per E, material.youngs_modulus_pa=E,
// material.wall_youngs_modulus_pa=E_w E/E_scene, time.dt_s=dt x dt_limit(E) / dt_limit(E_scene)
// (the scene's fraction of the stability limit), each "{:.6g}"; then Box2D when asked. Empty `youngs`: the
// scene's E and E/3.33, /10, /33.3. Throws InputError naming --youngs and the limit for a
// token that is not a positive number, an unsafe folder name, a duplicate, or outside the
// parameter's range.
std::vector<ClogTradeSetting> clog_trade_ladder(const std::string& scene_path, const std::vector<std::string>& base,
                                                const std::vector<std::string>& youngs, bool box2d);

// Plans every setting's runs without running or writing anything: InputError (naming
// --youngs or --box2d) for a setting the scene reader or the sweep planner refuses.
void check_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const ClogStudy& st, const SweepOptions& o);

// One setting at one (X_B, D/d).
struct ClogTradePoint {
  std::string setting, engine, run;  // run: its folder relative to OUT
  double youngs_pa = 0, dt_s = 0, dt_fraction_rayleigh = 0;
  double big_mass_fraction = 0, d_over_dm = 0;
  bool ok = false;
  std::string error;  // why there is no result
  std::vector<std::int64_t> sizes;
  double avalanches = 0, mean_size = 0, ci_lower = 0, ci_upper = 0, stderr_ = 0, rel_half_width = 0;
  double clog_probability = 0, flow_rate = 0;
  double wall_per_avalanche_s = 0, wall_per_sim_s = 0, particle_steps_per_avalanche = 0;
  // Against the reference at the same X_B and D/d (NaN where not compared).
  double ratio = 0, ratio_err = 0, welch_z = 0, welch_p = 0, ks_p = 0;
  std::string verdict;  // reference, within error, differs, too few avalanches, failed, no reference
};

// A point from a clog-study row (its <s>, CI and cost as clog-study computed them) and the
// run's grains and steps.
ClogTradePoint clog_trade_point(const ClogTradeSetting& s, const ClogStudyRow& row, std::uint64_t grains,
                                std::uint64_t steps);
// The comparisons and verdicts; the reference is the first point of each (X_B, D/d).
void compare_clog_points(std::vector<ClogTradePoint>& points);
// "cheapest DEM setting within error at every ratio: ..." (or none), one line.
std::string cheapest_within_error(const std::vector<ClogTradePoint>& points);

// The summary from the setting folders as written (runs missing or failed are rows with
// the reason), in ladder order. The same folders give the same summary.
std::vector<ClogTradePoint> summarize_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const ClogStudy& st,
                                                    const SweepOptions& o);
// Whether OUT holds any setting's clogging_study.json (what --recompute needs).
bool has_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const std::string& out_dir);

// Runs each setting (run_one: run_clog_study unless given, e.g. to hold its folder), one
// after the other, stopping at *o.stop (Interrupted), then summarizes.
using ClogStudyRunner = std::function<void(const ClogStudy&, const SweepOptions&)>;
std::vector<ClogTradePoint> run_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const ClogStudy& st,
                                              const SweepOptions& o, const ClogStudyRunner& run_one = {});

std::string clog_tradeoff_markdown(const std::vector<ClogTradePoint>& points);
// OUT/clog_tradeoff.{md,json,csv}, each atomically.
void write_clog_tradeoff(const std::string& out_dir, const std::vector<ClogTradePoint>& points);

}  // namespace hopper
