#include "compare/tolerances.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "core/input_error.hpp"

namespace hopper {
namespace {

constexpr MetricKind kAllKinds[] = {MetricKind::estimate, MetricKind::value,        MetricKind::profile,
                                    MetricKind::field,    MetricKind::distribution, MetricKind::rate,
                                    MetricKind::series,   MetricKind::derived};
constexpr const char* kRuleKeys = "match, kind, max_z, max_rel, max_abs, min_p, max_rel_rms, require, ignore, note";

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& what) {
  throw InputError(fmt::format("{}: {}: {}", file, key, what));
}

// One limit: its key, the metric's quantity it bounds, and whether it is an upper bound.
struct Limit {
  const char* key;
  double ToleranceRule::*bound;
  double Metric::*quantity;
  bool upper;
  const char* what;
};

constexpr Limit kLimits[] = {
    {"max_z", &ToleranceRule::max_z, &Metric::z, true, "|z|"},
    {"max_rel", &ToleranceRule::max_rel, &Metric::relative, true, "relative"},
    {"max_abs", &ToleranceRule::max_abs, &Metric::max_abs, true, "|difference|"},
    {"min_p", &ToleranceRule::min_p, &Metric::p_value, false, "p"},
    {"max_rel_rms", &ToleranceRule::max_rel_rms, &Metric::rel_rms, true, "relative RMS"},
};

bool limit_applies(std::string_view key, MetricKind k) {
  using K = MetricKind;
  switch (k) {
    case K::estimate: return key == "max_z" || key == "max_rel" || key == "max_abs" || key == "min_p";
    case K::value: return key == "max_rel" || key == "max_abs";
    case K::profile: return key == "min_p" || key == "max_z" || key == "max_abs" || key == "max_rel";
    case K::field: return key == "max_rel_rms" || key == "max_abs" || key == "min_p" || key == "max_z";
    case K::distribution: return key == "min_p";
    case K::rate: return key == "min_p" || key == "max_rel";
    case K::series: return key == "max_rel" || key == "max_abs";
    case K::derived: return key == "max_rel" || key == "max_abs";
  }
  return false;
}

// For estimates and values |a - b| is the difference itself (max_abs is "packing within
// 0.05 absolute"); profiles and fields carry their largest point difference in max_abs.
double quantity(const Metric& m, const Limit& l) {
  if (l.quantity == &Metric::max_abs &&
      (m.kind == MetricKind::estimate || m.kind == MetricKind::value || m.kind == MetricKind::derived))
    return std::abs(m.difference);
  return m.*(l.quantity);
}

bool rule_applies(const ToleranceRule& r, const Metric& m) {
  if (!glob_match(r.match, m.name)) return false;
  if (r.kind && *r.kind != m.kind) return false;
  // Only a rule naming series or derived judges them (compare/metrics.hpp says why).
  if (!r.kind && (m.kind == MetricKind::series || m.kind == MetricKind::derived)) return false;
  if (r.ignore) return true;
  for (const auto& l : kLimits)
    if (!std::isnan(r.*(l.bound)) && limit_applies(l.key, m.kind)) return true;
  return false;
}

// Where the class starting at pattern[i] == '[' ends (index of ']'), or npos.
std::size_t class_end(std::string_view p, std::size_t i) {
  std::size_t j = i + 1;
  if (j < p.size() && p[j] == '!') ++j;
  if (j < p.size() && p[j] == ']') ++j;  // a leading ']' is a member
  while (j < p.size() && p[j] != ']') ++j;
  return j < p.size() ? j : std::string_view::npos;
}

bool class_matches(std::string_view cls, char c) {  // cls: between '[' and ']'
  bool negate = false;
  if (!cls.empty() && cls[0] == '!') negate = true, cls.remove_prefix(1);
  bool hit = false;
  for (std::size_t k = 0; k < cls.size(); ++k) {
    if (k + 2 < cls.size() && cls[k + 1] == '-') {
      hit = hit || (c >= cls[k] && c <= cls[k + 2]);
      k += 2;
    } else {
      hit = hit || c == cls[k];
    }
  }
  return hit != negate;
}

std::string kind_list() {
  std::string s;
  for (auto k : kAllKinds) s += (s.empty() ? "" : ", ") + std::string(kind_name(k));
  return s;
}

double number(const toml::node& n, const std::string& file, const std::string& key) {
  if (auto v = n.value_exact<double>()) return *v;
  if (auto i = n.value_exact<int64_t>()) return double(*i);
  fail(file, key, "expected a number");
}

std::string text(const toml::node& n, const std::string& file, const std::string& key, const char* allowed) {
  if (!n.is_string()) fail(file, key, fmt::format("expected a string ({})", allowed));
  return n.value<std::string>().value();
}

ToleranceRule parse_rule(const toml::table& t, const std::string& file, const std::string& where) {
  ToleranceRule r;
  bool has_match = false;
  for (auto&& [k, v] : t) {
    const std::string key = where + "." + std::string(k.str());
    const std::string_view name = k.str();
    if (name == "match") {
      r.match = text(v, file, key, "a glob on measurement.key, e.g. \"outlet_flow.flow_rate\", \"key_area.*\", \"*\"");
      if (auto why = glob_problem(r.match); !why.empty()) fail(file, key, why);
      has_match = true;
    } else if (name == "kind") {
      const std::string s = text(v, file, key, ("one of " + kind_list()).c_str());
      for (auto kind : kAllKinds)
        if (s == kind_name(kind)) r.kind = kind;
      if (!r.kind) fail(file, key, fmt::format("'{}' is not one of {}", s, kind_list()));
    } else if (name == "require") {
      const std::string s = text(v, file, key, "\"all\" or \"any\"");
      if (s != "all" && s != "any") fail(file, key, fmt::format("'{}' is not \"all\" or \"any\"", s));
      r.any = s == "any";
    } else if (name == "ignore") {
      if (!v.is_boolean()) fail(file, key, "expected true or false");
      r.ignore = v.value<bool>().value();
    } else if (name == "note") {
      r.note = text(v, file, key, "why the rule is what it is");
    } else {
      const Limit* limit = nullptr;
      for (const auto& l : kLimits)
        if (name == l.key) limit = &l;
      if (!limit) fail(file, key, fmt::format("unknown key (allowed: {})", kRuleKeys));
      const double x = number(v, file, key);
      const bool probability = name == "min_p";
      if (!std::isfinite(x) || x < 0 || (probability && x > 1))
        fail(file, key, fmt::format("{:g} is out of range: {}", x, probability ? "[0, 1]" : "a number >= 0"));
      r.*(limit->bound) = x;
    }
  }
  if (!has_match) fail(file, where + ".match", "missing (a glob on measurement.key, e.g. \"*\")");
  bool any_limit = false;
  for (const auto& l : kLimits) any_limit = any_limit || !std::isnan(r.*(l.bound));
  if (r.ignore && any_limit) fail(file, where, "ignore = true takes no limits");
  if (!r.ignore && !any_limit)
    fail(file, where, "sets no limit (one of max_z, max_rel, max_abs, min_p, max_rel_rms) and is not ignore = true");
  if (r.kind) {
    bool usable = r.ignore;
    for (const auto& l : kLimits) usable = usable || (!std::isnan(r.*(l.bound)) && limit_applies(l.key, *r.kind));
    if (!usable) fail(file, where, fmt::format("none of its limits applies to a {}", kind_name(*r.kind)));
  }
  return r;
}

}  // namespace

std::string glob_problem(std::string_view p) {
  if (p.empty()) return "empty pattern (use \"*\" for every metric)";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const char c = p[i];
    if (c == '[') {
      const auto e = class_end(p, i);
      if (e == std::string_view::npos) return fmt::format("'{}': unclosed '[' at position {}", p, i + 1);
      i = e;
    } else if (c == ']') {
      return fmt::format("'{}': ']' without '[' at position {}", p, i + 1);
    } else if (std::isspace(static_cast<unsigned char>(c)) || !std::isprint(static_cast<unsigned char>(c))) {
      return fmt::format("'{}': blank or control character at position {} (metric names have none)", p, i + 1);
    }
  }
  // Metric names are "measurement.key": a pattern with neither '.' nor '*' matches nothing.
  if (p.find('.') == std::string_view::npos && p.find('*') == std::string_view::npos)
    return fmt::format("'{}' matches no metric: names are measurement.key (e.g. \"{}.*\")", p, p);
  return "";
}

bool glob_match(std::string_view p, std::string_view s) {
  // Iterative matching with one backtrack point for the last '*' (linear for these sizes).
  std::size_t i = 0, j = 0, star = std::string_view::npos, star_j = 0;
  while (j < s.size()) {
    if (i < p.size() && p[i] == '*') {
      star = i++, star_j = j;
      continue;
    }
    if (i < p.size()) {
      if (p[i] == '[') {
        const auto e = class_end(p, i);
        if (e != std::string_view::npos && class_matches(p.substr(i + 1, e - i - 1), s[j])) {
          i = e + 1, ++j;
          continue;
        }
      } else if (p[i] == '?' || p[i] == s[j]) {
        ++i, ++j;
        continue;
      }
    }
    if (star == std::string_view::npos) return false;
    i = star + 1, j = ++star_j;
  }
  while (i < p.size() && p[i] == '*') ++i;
  return i == p.size();
}

ToleranceSet parse_tolerances(const std::string& text_in, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text_in, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML parse error: {}", source, e.source().begin.line,
                                 e.source().begin.column, std::string(e.description())));
  }
  ToleranceSet set;
  set.source = source;
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (key == "description") {
      set.description = text(v, source, key, "what the set is for");
    } else if (key == "rule") {
      const toml::array* rules = v.as_array();
      if (!rules) fail(source, key, "expected an array of tables ([[rule]])");
      for (std::size_t i = 0; i < rules->size(); ++i) {
        const std::string where = fmt::format("rule[{}]", i + 1);
        const toml::table* t = (*rules)[i].as_table();
        if (!t) fail(source, where, "expected a table ([[rule]])");
        set.rules.push_back(parse_rule(*t, source, where));
      }
    } else {
      fail(source, key, "unknown key (allowed: description, rule)");
    }
  }
  if (set.rules.empty()) fail(source, "rule", "missing: a tolerance set needs at least one [[rule]]");
  return set;
}

ToleranceSet read_tolerances(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("{}: no such tolerance file", path));
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("{}: is a directory, not a tolerance file", path));
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the tolerance file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_tolerances(ss.str(), path);
}

const ToleranceRule* find_rule(const ToleranceSet& set, const Metric& m) {
  for (const auto& r : set.rules)
    if (rule_applies(r, m)) return &r;
  return nullptr;
}

void judge(Metric& m, const ToleranceSet& set) {
  if (m.setting) {  // an input or a bookkeeping count: no tolerance set judges it
    m.verdict = Verdict::info, m.rule = "", m.reason = "setting: an input or bookkeeping count, not judged";
    return;
  }
  const ToleranceRule* r = find_rule(set, m);
  m.rule = r ? r->match : "";
  if (!r) {
    m.verdict = Verdict::info;
    m.reason = m.kind == MetricKind::derived ? "derived: a function of a tested statistic, not judged by itself"
                                             : "no rule applies";
    return;
  }
  if (r->ignore) {
    m.verdict = Verdict::info;
    m.reason = r->note.empty() ? "ignored" : "ignored: " + r->note;
    return;
  }
  if (!m.not_compared.empty()) {
    m.verdict = m.mismatch ? Verdict::fail : Verdict::info;
    m.reason = m.not_compared;
    return;
  }
  int tested = 0, held = 0;
  std::string why;
  for (const auto& l : kLimits) {
    const double bound = r->*(l.bound);
    if (std::isnan(bound) || !limit_applies(l.key, m.kind)) continue;
    const double q = quantity(m, l);
    if (std::isnan(q)) continue;  // this metric has no such number (no error bars)
    ++tested;
    const bool ok = l.upper ? q <= bound : q >= bound;
    held += ok;
    why += fmt::format("{}{} {:.3g} {} {:g}", why.empty() ? "" : (r->any ? " or " : " and "), l.what, q,
                       ok ? (l.upper ? "<=" : ">=") : (l.upper ? ">" : "<"), bound);
  }
  if (tested == 0) {
    m.verdict = Verdict::info, m.reason = "nothing the rule bounds could be computed";
    return;
  }
  const bool pass = r->any ? held > 0 : held == tested;
  m.verdict = pass ? Verdict::pass : Verdict::fail;
  m.reason = why;
}

void apply_tolerances(std::vector<Metric>& metrics, const ToleranceSet& set) {
  for (auto& m : metrics) {
    judge(m, set);
    // A replica run's flow rates are information: the point's pooled Q and key-area Q judge
    // them (compare/sweep_tables.cpp). Its other metrics have no pooled counterpart and are
    // judged run against run (replica r on pile r), and a number against NaN fails as ever.
    const bool pooled = m.name.rfind("outlet_flow.flow_rate", 0) == 0 || m.name.rfind("key_area.flow_rate", 0) == 0;
    if (m.replica_of.empty() || m.setting || m.mismatch || !pooled) continue;
    const std::string alone = m.verdict == Verdict::info ? std::string("info")
                                                         : fmt::format("{}", verdict_name(m.verdict));
    m.reason = fmt::format("replica of point {}, the point's pooled metrics judge: alone {}{}", m.replica_of, alone,
                           m.reason.empty() ? "" : " (" + m.reason + ")");
    m.verdict = Verdict::info;
  }
}

}  // namespace hopper
