// The typed results of one run (schema "hopper-results", version 2), below the protocol:
// the protocol fills the provenance, the fill and the timing; each observer writes its own
// `Measurement` under its name. `io/results_json` writes and reads it (version 1 files
// are read too), so `hopper compare`, `hopper plot` and the sweeps read what runs wrote.
// Every number carries its unit in the key or in its `unit` field.
#pragma once
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hopper {

inline constexpr int kResultsSchemaVersion = 2;

// A time-averaged quantity with its error bar (block averaging, measure/stats.hpp).
struct Estimate {
  double mean = NAN, stderr_ = NAN;
  std::string unit;
  int blocks = 0;
  double first_half = NAN, second_half = NAN;
  bool steady = false;  // the halves agree within 3 combined errors
};

// A quantity against a coordinate (angular or height profiles), point by point with errors.
struct Profile {
  std::string x_name, x_unit, unit;
  std::vector<double> x, mean, stderr_;
};

// A per-sample time series, aligned with Results::t_s.
struct Series {
  std::string unit;
  std::vector<double> values;
};

// One observer's part of the results.
struct Measurement {
  std::map<std::string, Estimate> estimates;
  std::map<std::string, double> values;  // plain numbers: counts, fractions, heights (unit in the key)
  std::map<std::string, Profile> profiles;
  std::map<std::string, Series> series;
  nlohmann::json extra = nlohmann::json::object();  // anything else (regions, lists, sidecar file names)
};

struct FillInfo {
  std::int64_t n_small = 0, n_big = 0;
  double mass_fraction_big = 0;  // realized X_B
  double pour_time_s = 0, settle_time_s = 0;
  bool settled = false;
  double ke_per_grain = 0;  // at the end of settling, units of m_S g* d_S
  double pile_top_m = 0;    // free-surface height of the settled pile
  std::string pile_from;    // the pile file this run started from, if any
};

struct SceneInfo {
  std::string source, kind, sha256, fill_hash, resolved_toml;
};

// A run of a documented reduction of another scene (core/scene.hpp Scene::Reduction): what
// it reduces and the bias measured for it, so that its numbers are read beside that bias.
struct ReductionInfo {
  std::string of;                       // the full scene file
  std::vector<std::string> changes;     // "fill.fill_height_mm: 425 -> 175", the file against `of`
  std::string quantity;                 // "outlet_flow.flow_rate"
  double bias_lo_pct = NAN, bias_hi_pct = NAN;  // 100 (reduced - full) / full, measured
  std::string measured, source;
  std::vector<std::string> overridden;  // reduced keys this run's --set changed again
};

struct DerivedValue {
  std::string name;
  double value = 0;
  std::string unit;
};

struct Timing {
  std::uint64_t steps = 0, recycled = 0;
  double wall_s = 0, measured_wall_s = 0, particle_steps_per_s = 0;
  double measured_sim_s = 0;  // simulated time of the measured phases
};

struct Results {
  int schema_version = kResultsSchemaVersion;
  std::string engine, version, git, build;  // build: compiler, target, flags (version.hpp kBuild)
  std::int64_t seed = 0;
  int threads = 1;       // asked for (after lowering to the usable CPUs)
  int threads_used = 1;  // what the engine's passes used at the end (Simulator::threads_used)
  SceneInfo scene;
  std::optional<ReductionInfo> reduction;  // written only for a reduced scene
  std::vector<DerivedValue> derived;
  bool hopper = true;  // a hopper scene (fill, outlet) or a free one
  std::size_t grains = 0;
  FillInfo fill;
  std::vector<double> t_s;  // end times of the measured samples
  std::map<std::string, Measurement> measurements;  // by observer name
  Timing timing;
  std::vector<std::string> snapshots;  // files written, relative to nothing (as given)
  nlohmann::json final_grains;         // free validation scenes: the grains' end state

  // Shortcuts for the quantities every hopper run has (NaN estimate when absent).
  const Estimate& estimate(const std::string& measurement, const std::string& key) const;
  double value(const std::string& measurement, const std::string& key) const;
  const Estimate& outlet_flow() const { return estimate("outlet_flow", "flow_rate"); }
  double bulk_packing() const { return value("bulk_packing", "packing_fraction"); }
};

}  // namespace hopper
