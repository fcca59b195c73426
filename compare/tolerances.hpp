// Tolerance sets: which differences between two runs are acceptable, per metric (TOML,
// data/tolerances/*.toml). A file holds an optional `description` and an ordered list of
// rules; the first rule that applies to a metric decides its verdict:
//
//   [[rule]]
//   match = "outlet_flow.flow_rate"   # glob on "measurement.key": * any run, ? one char, [a-z] [!x] classes
//   kind = "estimate"                 # optional: estimate, value, profile, field, distribution, rate, series, derived
//   max_z = 3                         # |a - b| / sqrt(ea^2 + eb^2) (profiles, fields: the worst point's pull)
//   max_rel = 0.02                    # |a - b| / max(|a|, |b|) (profiles: largest point difference / profile scale)
//   max_abs = 0.05                    # |a - b| (profiles, fields: the largest point/cell difference)
//   min_p = 0.01                      # the test's p-value (chi^2 for profiles and fields, KS, rates, Welch)
//   max_rel_rms = 0.1                 # fields: RMS(a - b) / RMS((a + b) / 2)
//   require = "any"                   # "all" (default): every limit holds; "any": one suffices
//   ignore = true                     # not comparable: reported as info, never a failure
//   note = "why"                      # shown in the report
//
// A rule applies when its pattern matches, its kind (if given) is the metric's, and it
// sets a limit that kind has (estimate: max_z, max_rel, max_abs, min_p; value: max_rel,
// max_abs; profile: min_p, max_z, max_abs, max_rel; field: max_rel_rms, max_abs, min_p, max_z;
// distribution: min_p; rate: min_p, max_rel; series: max_rel, max_abs, the largest sample
// difference; derived: max_rel, max_abs; only rules that name kind = "series" apply to series,
// only rules that name kind = "derived" to derived numbers) or is `ignore`. So `match = "*"` with
// `max_z` covers the metrics with error bars and lets plain values fall through to the
// next rule. A metric no rule applies to is information only; a setting (Metric::setting)
// is never judged, whatever the rules say.
//
// Bad files (TOML errors, unknown keys, wrong types, bad patterns, limits out of range)
// throw InputError "FILE: rule[N].KEY: what is wrong (allowed: ...)", N counted from 1.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "compare/metrics.hpp"

namespace hopper {

struct ToleranceRule {
  std::string match;
  std::optional<MetricKind> kind;
  bool ignore = false;
  bool any = false;  // require = "any"
  double max_z = NAN, max_rel = NAN, max_abs = NAN, min_p = NAN, max_rel_rms = NAN;
  std::string note;
};

struct ToleranceSet {
  std::string source, description;
  std::vector<ToleranceRule> rules;
};

// "" when `pattern` is a valid glob on "measurement.key", else why not.
std::string glob_problem(std::string_view pattern);
// Whole-string glob match: '*' any run of characters (dots included), '?' one character,
// '[abc]', '[a-z]', '[!abc]' classes; every other character stands for itself.
bool glob_match(std::string_view pattern, std::string_view name);

ToleranceSet parse_tolerances(const std::string& text, const std::string& source);
ToleranceSet read_tolerances(const std::string& path);

// The first rule that applies to `m`, or nullptr.
const ToleranceRule* find_rule(const ToleranceSet& set, const Metric& m);
// Sets m.verdict, m.rule (the rule's pattern) and m.reason (each limit against its value).
void judge(Metric& m, const ToleranceSet& set);
void apply_tolerances(std::vector<Metric>& metrics, const ToleranceSet& set);

}  // namespace hopper
