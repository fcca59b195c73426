// Every metric two runs share, found generically from their results (io/results_record.hpp),
// with the statistical test that fits each (compare/stats.hpp):
//
// | kind         | from                                   | numbers                          | test |
// | ------------ | -------------------------------------- | -------------------------------- | ---- |
// | estimate     | measurements.M.estimates.K             | mean +- stderr                   | Welch, dof = blocks - 1 |
// | value        | measurements.M.values.K                | plain number                     | none: relative difference |
// | profile      | measurements.M.profiles.K, same x grid | point by point                   | chi^2, worst point |
// | field        | fields.bin (extra.file) array K        | grid; A, B = mean over cells     | RMS, max; chi^2 when K_stderr is there |
// | distribution | clogging.extra.avalanche_sizes         | integer sizes                    | two-sample Kolmogorov-Smirnov |
// | rate         | clogging.extra.arches per measured s   | count / exposure                 | conditional binomial (Poisson rates) |
// | series       | measurements.M.series.K, same t_s      | sample by sample; A, B = means   | none: largest relative difference |
// | derived      | clogging.values (CI bounds, fits, ...) | plain number                     | none: judged through its test above |
//
// Derived numbers are functions of a distribution or rate that has its own test (a CI's
// bound, a fitted tail scale, a mean size, a clog count): their relative difference says
// nothing a test does not say better (a CI's lower bound 0.94 against 5.6 is p = 0.8 by
// KS), so only a rule naming kind = "derived" judges them (identity checks: identical.toml,
// regression.toml). Settings (protocol inputs and bookkeeping counts: target_avalanches,
// interval_s, unclog_retries, tail_start, tail_count) are not results at all: listed apart
// (Metric::setting), never judged.
//
// Series are chaotic sample by sample: between two physics settings they are compared
// through their means (a series' observer writes its block-averaged mean as an estimate),
// and the shipped sets leave them as information. Only a regression of one build judges
// them (data/tolerances/identical.toml: every sample bit for bit); a series metric is named
// "M.K.series", apart from the estimate "M.K" of its mean. Each
// metric is named "M.K", the name tolerance patterns match. Provenance (engines,
// versions, scene hashes, seeds, threads) is listed as information, never judged.
//
// Relative difference: |a - b| / max(|a|, |b|) (0 when both are 0): symmetric in A and B,
// and bounded (at most 2), so a value near zero on one side cannot blow it up. Profiles:
// the largest |a_i - b_i| over the largest |a_i|, |b_i| (the profile's scale).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "io/fields_io.hpp"
#include "io/results_record.hpp"

namespace hopper {

enum class MetricKind { estimate, value, profile, field, distribution, rate, series, derived };
enum class Verdict { pass, fail, info };

const char* kind_name(MetricKind k);     // "estimate", "value", ...
const char* verdict_name(Verdict v);     // "PASS", "FAIL", "info"

struct Metric {
  std::string row;   // the sweep row ("" for two runs)
  std::string name;  // "measurement.key": what tolerance patterns match
  MetricKind kind = MetricKind::value;
  std::string unit;
  double a = NAN, b = NAN;          // means, values, a profile's worst point, a field's mean
  double err_a = NAN, err_b = NAN;  // their standard errors (NaN: none)
  double difference = NAN;          // a - b
  double difference_err = NAN;      // combined error sqrt(err_a^2 + err_b^2)
  double relative = NAN;            // |a - b| / max(|a|, |b|); profiles: max |a_i - b_i| / max |a_i|, |b_i|
  double z = NAN;                   // |a - b| / combined error; profiles, fields: worst |pull|
  double p_value = NAN;             // Welch, chi^2, KS or rate test (NaN: no test)
  double rms = NAN, max_abs = NAN;  // fields: RMS and max |a - b| over cells; profiles: max |a - b|
  double rel_rms = NAN;             // fields: RMS / RMS of (a + b) / 2
  std::string test;                 // what the test found, one line
  // Why it could not be tested ("" when it was). `mismatch`: the two sides disagree in
  // kind (a number against NaN): a failure unless a rule ignores it; otherwise (both
  // NaN, grids that differ) only information.
  std::string not_compared;
  bool mismatch = false;
  bool setting = false;  // an input or bookkeeping count: listed apart, never judged
  // A replica run of a sweep point with N >= 2 piles (compare/sweep_tables.hpp): the point
  // this run is a pile of. Information only: the tolerance rule is applied and its verdict
  // shown in the reason, but the point's pooled metrics ("point.*" of row "point NAME") judge.
  std::string replica_of;
  // Filled by apply_tolerances (compare/tolerances.hpp).
  Verdict verdict = Verdict::info;
  std::string rule, reason;
};

// A profile pair for the overlay plots.
struct ProfileOverlay {
  std::string row, name;
  Profile a, b;
};

// A series pair for the overlay plots (drawn, not judged).
struct SeriesOverlay {
  std::string row, name, unit;
  std::vector<double> t_a, a, t_b, b;  // t: the runs' t_s
};

// One field array of both runs on the same grid (row-major, iy = 0 at the bottom); the
// difference map is a - b.
struct FieldPair {
  std::string row, name;
  int nx = 0, ny = 0;
  double x0_mm = 0, y0_mm = 0, cell_mm = 0;
  std::vector<double> a, b;
};

// Avalanche sizes of both runs for the histogram overlay.
struct SizesPair {
  std::string row, name;
  std::vector<double> a, b;
};

struct ProvenanceLine {
  std::string row, what, a, b;
  bool equal = false;
};

struct Comparison {
  std::string label_a, label_b;  // the paths given
  std::string engine_a, engine_b;
  std::vector<ProvenanceLine> provenance;
  // What differs between the runs' resolved scenes, engines, seeds, threads and builds
  // ("material.friction: 0.5 vs 0.495"; sweeps: "ROW: ..."), compare/provenance_diff.hpp.
  std::vector<std::string> differences;
  std::vector<Metric> metrics;
  std::vector<ProfileOverlay> profiles;
  std::vector<SeriesOverlay> series;
  std::vector<FieldPair> fields;
  std::vector<SizesPair> sizes;
  std::vector<std::string> notes;  // rows in one sweep only, and the like
};

// A run: its results and the directory its sidecar files (fields.bin) sit in.
struct RunData {
  Results results;
  std::filesystem::path dir;
};

double relative_difference(double a, double b);

// Plain values of a measurement that are not measured results: "setting" (an input or a
// bookkeeping count, never judged), "derived" (a function of a tested distribution or
// rate: kind derived; also outlet_flow's kg/s and mass out, the flow-rate estimate in
// other units) or "" (a result, kind value).
std::string value_role(const std::string& name);

// The metrics of one pair of measurements under the same name (pure: no files).
Metric compare_estimate(const std::string& name, const Estimate& a, const Estimate& b);
Metric compare_value(const std::string& name, double a, double b);
Metric compare_profile(const std::string& name, const Profile& a, const Profile& b);
Metric compare_series(const std::string& name, const std::vector<double>& t_a, const std::vector<double>& a,
                      const std::vector<double>& t_b, const std::vector<double>& b);
Metric compare_field(const std::string& name, const FieldSet& a, const FieldSet& b, std::size_t ia,
                     std::size_t ib);
// Avalanche sizes: the KS test of the distributions and the Welch test of the means
// (stderr sd / sqrt(n), dof n - 1). Two metrics: "NAME" and "NAME.mean".
std::vector<Metric> compare_sizes(const std::string& name, const std::vector<double>& a,
                                  const std::vector<double>& b);

// Everything two runs share, appended to `out` under `row`. Reads the fields sidecars.
void compare_runs(const RunData& a, const RunData& b, const std::string& row, Comparison& out);

// Two results files or run directories, or two sweep directories (each with table.json).
// Throws InputError (exit 2) naming the file for unreadable input, a sweep against a
// single run, or two runs with nothing in common.
Comparison compare_paths(const std::string& path_a, const std::string& path_b);

// The tolerance set a comparison defaults to (file stem in data/tolerances/):
// "regression" when every pair shares engine and scene sha256, "dem_vs_box2d" when the
// engines differ, else "timestep".
std::string default_tolerance_set(const Comparison& c);

}  // namespace hopper
