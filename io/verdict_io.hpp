// verdict.json, what `hopper compare --report DIR` concluded (compare/report.cpp fills the
// record from a comparison; written and read only here): the two sides, the tolerance
// set, the overall pass, the counts, the provenance lines, every metric's numbers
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
};

struct VerdictProvenance {
  std::string row, what, a, b;
  bool equal = false;
};

struct VerdictFile {
  std::string a, b, tolerances;
  bool overall_pass = false;
  int pass = 0, fail = 0, info = 0;
  std::vector<VerdictProvenance> provenance;
  std::vector<VerdictMetric> metrics;
  std::vector<std::string> notes;
};

void write_verdict(const std::string& path, const VerdictFile& v);
VerdictFile read_verdict(const std::string& path);  // InputError naming the file

}  // namespace hopper
