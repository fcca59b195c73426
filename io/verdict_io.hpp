// verdict.json, what `hopper compare --report DIR` concluded (compare/report.cpp fills the
// record from a comparison; written and read only here): the two sides, the tolerance
// set, the overall verdict and pass, the counts (settings apart), what differs between the runs, the provenance lines, every metric's numbers
// (NaN as null) with its verdict ("PASS", "FAIL", "info"), rule and reason, and the notes.
#pragma once
#include <cmath>
#include <string>
#include <vector>

namespace hopper {

struct VerdictMetric {
  std::string row, name, kind, unit;
  double a = NAN, b = NAN, err_a = NAN, err_b = NAN, difference = NAN, difference_err = NAN, relative = NAN, z = NAN,
         p_value = NAN, rms = NAN, max_abs = NAN, rel_rms = NAN;
  std::string test, not_compared, verdict, rule, reason;
  bool setting = false;  // an input or bookkeeping count: listed, never judged
};

struct VerdictProvenance {
  std::string row, what, a, b;
  bool equal = false;
};

struct VerdictFile {
  std::string a, b, tolerances;
  std::string verdict;  // "PASS", "FAIL" or "NOTHING JUDGED" (no rule judged any metric)
  bool overall_pass = false;
  int pass = 0, fail = 0, info = 0, settings = 0;
  std::vector<std::string> differences;  // what differs between the runs' scenes, engines, seeds, threads, builds
  std::vector<VerdictProvenance> provenance;
  std::vector<VerdictMetric> metrics;
  std::vector<std::string> notes;
};

void write_verdict(const std::string& path, const VerdictFile& v);
VerdictFile read_verdict(const std::string& path);  // InputError naming the file

}  // namespace hopper
