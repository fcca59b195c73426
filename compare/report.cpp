#include "compare/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include "core/input_error.hpp"
#include "io/atomic_file.hpp"
#include "io/json_file.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json num(double v) { return json_number(v); }

std::string g(double v, int digits = 6) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", v, digits);
}

std::string with_error(double v, double e, const char* pm, int digits = 6) {
  if (!std::isfinite(e)) return g(v, digits);
  return fmt::format("{} {} {}", g(v, digits), pm, g(e, 2));
}

// A profile shares its name with the estimate of the same quantity (key_area.flow_rate):
// "(profile)" names it apart, so every row of a table names one metric.
bool shares_name(const Comparison& c, const Metric& m) {
  return std::any_of(c.metrics.begin(), c.metrics.end(),
                     [&](const Metric& o) { return &o != &m && o.row == m.row && o.name == m.name; });
}

std::string label(const Comparison& c, const Metric& m) {
  std::string s = m.row.empty() ? m.name : m.row + "/" + m.name;
  if (m.kind == MetricKind::profile && shares_name(c, m)) s += " (profile)";
  if (!m.unit.empty() && m.unit != "-") s += " [" + m.unit + "]";
  return s;
}

// `digits`: 6 in the report, 4 on the terminal (120 columns).
std::string side(const Metric& m, bool a, const char* pm, int digits = 6) {
  const double v = a ? m.a : m.b, e = a ? m.err_a : m.err_b;
  switch (m.kind) {
    case MetricKind::distribution: return std::isnan(v) ? "-" : fmt::format("{} sizes", g(v));
    case MetricKind::field: return std::isnan(v) ? "-" : g(v, std::min(digits, 5)) + " (mean)";
    default: return with_error(v, e, pm, digits);
  }
}

std::string difference(const Metric& m, const char* pm, int digits = 6, bool percent = true) {
  if (!m.not_compared.empty()) return "-";
  switch (m.kind) {
    case MetricKind::distribution: return fmt::format("D = {}", g(m.difference, 3));
    case MetricKind::field: return fmt::format("RMS {} (max {})", g(m.rms, 3), g(m.max_abs, 3));
    default: {
      std::string s = with_error(m.difference, m.difference_err, pm, digits);
      if (percent && std::isfinite(m.relative)) s += fmt::format(" ({} %)", g(100 * m.relative, 3));
      return s;
    }
  }
}

// `s` cut to `width` characters ("..." at the end when cut).
std::string fit(const std::string& s, std::size_t width) {
  if (s.size() <= width) return s;
  return width <= 3 ? s.substr(0, width) : s.substr(0, width - 3) + "...";
}

// `s` wrapped at spaces to lines of at most `width` (a longer word, e.g. a path, keeps its
// own line whole), continuation lines indented by two: notes name files, never cut them.
std::string wrap(const std::string& s, std::size_t width) {
  std::string out, line;
  std::size_t pos = 0;
  while (pos < s.size()) {
    const std::size_t end = std::min(s.find(' ', pos), s.size());
    const std::string word = s.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.size() + 1 + word.size() > width && line != "  ") out += line + "\n", line = "  ";
    line += (line.empty() || line == "  " ? "" : " ") + word;
  }
  return out + line;
}

std::string test_text(const Metric& m) { return m.not_compared.empty() ? m.test : m.not_compared; }

std::string verdict_text(const Metric& m) {
  return m.reason.empty() ? verdict_name(m.verdict) : fmt::format("{} ({})", verdict_name(m.verdict), m.reason);
}

// The terminal's verdict: PASS and FAIL with their reason; info with its cause only
// ("ignored", "derived", "NaN in both"): the rule's note is in the report.
std::string short_verdict(const Metric& m) {
  if (m.verdict != Verdict::info || m.reason.empty()) return verdict_text(m);
  return fmt::format("info ({})", m.reason.substr(0, m.reason.find(':')));
}

std::string safe_name(const std::string& row, const std::string& name) {
  std::string s = row.empty() ? name : fmt::format("{}_{}", row, name);
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '_';
  return s;
}

struct Counts {
  int pass = 0, fail = 0, info = 0, settings = 0;
};

Counts count(const Comparison& c) {
  Counts n;
  for (const auto& m : c.metrics)
    (m.setting ? n.settings : m.verdict == Verdict::pass ? n.pass : m.verdict == Verdict::fail ? n.fail : n.info)++;
  return n;
}

std::string summary(const Comparison& c) {
  const Counts n = count(c);
  const Overall o = overall_verdict(c);
  std::string s = fmt::format("{}: {} pass, {} fail, {} info", overall_name(o), n.pass, n.fail, n.info);
  if (n.settings) s += fmt::format(", {} settings (not judged)", n.settings);
  if (o == Overall::nothing_judged) s += fmt::format(": no rule judged any metric (exit {})", overall_exit_code(o));
  return s;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char ch : s) out.append(ch == '|' ? "\\|" : std::string_view(&ch, 1));
  return out;
}

std::string fail_text(const Metric& m) {
  return m.reason.empty() ? std::string("**FAIL**") : fmt::format("**FAIL** ({})", m.reason);
}

}  // namespace

Overall overall_verdict(const Comparison& c) {
  const Counts n = count(c);
  if (n.fail > 0) return Overall::fail;
  return n.pass > 0 ? Overall::pass : Overall::nothing_judged;
}

const char* overall_name(Overall o) {
  switch (o) {
    case Overall::pass: return "PASS";
    case Overall::fail: return "FAIL";
    case Overall::nothing_judged: return "NOTHING JUDGED";
  }
  return "?";
}

int overall_exit_code(Overall o) {
  switch (o) {
    case Overall::pass: return 0;
    case Overall::fail: return 1;
    case Overall::nothing_judged: return 3;
  }
  return 1;
}

bool overall_pass(const Comparison& c) { return overall_verdict(c) == Overall::pass; }

std::string terminal_table(const Comparison& c) {
  // Column caps (the verdict takes what is left of 120): long labels and numbers are cut
  // with "...", the report has them whole.
  // A - B, the test and the rule are in the report; the verdict's reason names the
  // quantity that decided it (|z|, relative, p).
  constexpr std::array<std::size_t, 3> cap{40, 20, 20};
  std::vector<std::array<std::string, 4>> rows{{"metric", "A", "B", "verdict"}};
  for (const auto& m : c.metrics)
    if (!m.setting) rows.push_back({label(c, m), side(m, true, "+-", 4), side(m, false, "+-", 4), short_verdict(m)});
  std::array<std::size_t, 3> width{};
  for (const auto& r : rows)
    for (std::size_t k = 0; k < 3; ++k) width[k] = std::min(cap[k], std::max(width[k], r[k].size()));
  std::string out;
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t k = 0; k < 3; ++k) line += fmt::format("{:<{}}  ", fit(r[k], width[k]), width[k]);
    out += fit(line + r[3], kTerminalWidth) + "\n";
  }
  std::string settings;
  for (const auto& m : c.metrics)
    if (m.setting) settings += fmt::format("{}{} {} vs {}", settings.empty() ? "" : "; ", label(c, m), g(m.a, 4), g(m.b, 4));
  if (!settings.empty()) {
    // Wrapped at 120 columns, breaking after "; ".
    std::string line = "settings (inputs, bookkeeping; not judged): ";
    std::size_t pos = 0;
    while (pos < settings.size()) {
      std::size_t next = settings.find("; ", pos);
      std::string item = settings.substr(pos, next == std::string::npos ? std::string::npos : next + 2 - pos);
      pos = next == std::string::npos ? settings.size() : next + 2;
      if (line.size() + item.size() > kTerminalWidth && line.size() > 2) {
        while (!line.empty() && line.back() == ' ') line.pop_back();
        out += line + "\n", line = "  ";
      }
      line += item;
    }
    out += fit(line, kTerminalWidth) + "\n";
  }
  for (const auto& n : c.notes) out += wrap("note: " + n, kTerminalWidth) + "\n";
  out += summary(c) + "\n";
  return out;
}

VerdictFile verdict_record(const Comparison& c, const ToleranceSet& set) {
  VerdictFile v;
  v.a = c.label_a, v.b = c.label_b, v.tolerances = set.source, v.overall_pass = overall_pass(c);
  v.verdict = overall_name(overall_verdict(c));
  const Counts n = count(c);
  v.pass = n.pass, v.fail = n.fail, v.info = n.info, v.settings = n.settings;
  v.differences = c.differences;
  for (const auto& p : c.provenance) v.provenance.push_back({p.row, p.what, p.a, p.b, p.equal});
  for (const auto& m : c.metrics)
    v.metrics.push_back({m.row, m.name, kind_name(m.kind), m.unit, m.a, m.b, m.err_a, m.err_b, m.difference,
                         m.difference_err, m.relative, m.z, m.p_value, m.rms, m.max_abs, m.rel_rms, m.test,
                         m.not_compared, verdict_name(m.verdict), m.rule, m.reason, m.setting});
  v.notes = c.notes;
  return v;
}

json write_plot_plan(const Comparison& c, const std::string& dir) {
  json plan = {{"label_a", c.label_a}, {"label_b", c.label_b}, {"engine_a", c.engine_a}, {"engine_b", c.engine_b},
               {"out_dir", fs::absolute(dir).string()}};
  // Metrics a rule ignores are not comparable: nothing to draw.
  auto ignored = [&](const std::string& row, const std::string& name) {
    for (const auto& m : c.metrics)
      if (m.row == row && m.name == name) return m.reason.starts_with("ignored");
    return false;
  };
  auto test_of = [&](const std::string& row, const std::string& name) {
    for (const auto& m : c.metrics)
      if (m.row == row && m.name == name) return fmt::format("{}: {}", verdict_name(m.verdict), m.test);
    return std::string();
  };
  json profiles = json::array();
  for (const auto& p : c.profiles) {
    if (ignored(p.row, p.name)) continue;
    auto side_json = [](const Profile& q) {
      json mean = json::array(), err = json::array();
      for (double v : q.mean) mean.push_back(num(v));
      for (double v : q.stderr_) err.push_back(num(v));
      return json{{"mean", mean}, {"stderr", err}};
    };
    json x = json::array();
    for (double v : p.a.x) x.push_back(num(v));
    profiles.push_back({{"row", p.row}, {"name", p.name}, {"x_name", p.a.x_name}, {"x_unit", p.a.x_unit},
                        {"unit", p.a.unit}, {"x", x}, {"a", side_json(p.a)}, {"b", side_json(p.b)},
                        {"test", test_of(p.row, p.name)}, {"png", fmt::format("profile_{}.png", safe_name(p.row, p.name))}});
  }
  json series = json::array();
  for (const auto& s : c.series) {
    auto arr = [](const std::vector<double>& v) {
      json j = json::array();
      for (double x : v) j.push_back(num(x));
      return j;
    };
    json item = {{"row", s.row}, {"name", s.name}, {"unit", s.unit}, {"t_a", arr(s.t_a)}, {"a", arr(s.a)},
                 {"t_b", arr(s.t_b)}, {"b", arr(s.b)}, {"png", fmt::format("series_{}.png", safe_name(s.row, s.name))}};
    // The estimate of the same name (the series' block-averaged mean): drawn as bands.
    for (const auto& m : c.metrics)
      if (m.row == s.row && m.name == s.name && m.kind == MetricKind::estimate) {
        item["estimate"] = {{"a", num(m.a)}, {"err_a", num(m.err_a)}, {"b", num(m.b)}, {"err_b", num(m.err_b)},
                            {"test", fmt::format("{}: {}", verdict_name(m.verdict), m.test)}};
      }
    series.push_back(item);
  }
  json fields = json::array();
  for (const auto& f : c.fields) {
    if (ignored(f.row, f.name)) continue;
    const std::string file = safe_name(f.row, f.name) + ".bin";  // "fields_packing_fraction.bin"
    write_atomic(
        (fs::path(dir) / file).string(),
        [&](std::ostream& o) {
          const auto put = [&](const std::vector<double>& v) {
            o.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(double)));
          };
          std::vector<double> d(f.a.size());
          for (std::size_t i = 0; i < d.size(); ++i) d[i] = f.a[i] - f.b[i];  // NaN where either is empty
          put(f.a), put(f.b), put(d);
        },
        true);
    fields.push_back({{"row", f.row}, {"name", f.name}, {"nx", f.nx}, {"ny", f.ny}, {"x0_mm", f.x0_mm},
                      {"y0_mm", f.y0_mm}, {"cell_mm", f.cell_mm}, {"file", file}, {"arrays", {"a", "b", "a_minus_b"}},
                      {"test", test_of(f.row, f.name)}, {"png", safe_name(f.row, f.name) + ".png"}});
  }
  json sizes = json::array();
  for (const auto& s : c.sizes)
    if (!ignored(s.row, s.name))
      sizes.push_back({{"row", s.row}, {"name", s.name}, {"a", s.a}, {"b", s.b}, {"test", test_of(s.row, s.name)},
                     {"png", fmt::format("sizes_{}.png", safe_name(s.row, s.name))}});
  plan["profiles"] = profiles, plan["series"] = series, plan["fields"] = fields, plan["sizes"] = sizes;
  return plan;
}

std::string markdown_report(const Comparison& c, const ToleranceSet& set, const json& plan, bool pngs_drawn) {
  std::string md = fmt::format("# Comparison: {} against {}\n\n", c.label_a, c.label_b);
  md += fmt::format("**{}**. Tolerances: `{}`{}.\n\n", summary(c), set.source,
                    set.description.empty() ? "" : " (" + set.description + ")");
  md += "## What differs between the runs (resolved scenes, engines, seeds, threads, builds)\n\n";
  if (c.differences.empty()) md += "Nothing.\n";
  for (const auto& d : c.differences) md += "- `" + md_cell(d) + "`\n";
  md += "\n";
  md += "Generated by `hopper compare` (compare/report.cpp); verdict.json holds every number.\n\n";
  const bool rows = std::any_of(c.provenance.begin(), c.provenance.end(), [](const auto& p) { return !p.row.empty(); });
  md += fmt::format("## Provenance (information, not verdicts)\n\n|{} what | A | B | equal |\n|{} --- | --- | --- | --- |\n",
                    rows ? " row |" : "", rows ? " --- |" : "");
  for (const auto& p : c.provenance)
    md += fmt::format("|{} {} | {} | {} | {} |\n", rows ? fmt::format(" {} |", md_cell(p.row)) : std::string(), p.what, md_cell(p.a),
                      md_cell(p.b), p.equal ? "yes" : "**no**");
  md += "\n## Metrics\n\nA - B with its combined error and the relative difference |A - B| / max(|A|, |B|). "
        "Profiles: A and B at the worst point. Fields: means over the cells both grids fill.\n\n"
        "| metric | A | B | A - B | test | verdict | rule |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& m : c.metrics)
    if (!m.setting)
    md += fmt::format("| `{}` | {} | {} | {} | {} | {} | `{}` |\n", md_cell(label(c, m)), side(m, true, "±"),
                      side(m, false, "±"), difference(m, "±"), md_cell(test_text(m)),
                      md_cell(m.verdict == Verdict::fail ? fail_text(m) : verdict_text(m)),
                      m.rule.empty() ? "-" : m.rule);
  if (std::any_of(c.metrics.begin(), c.metrics.end(), [](const Metric& m) { return m.setting; })) {
    md += "\n## Settings (protocol inputs and bookkeeping counts: listed, never judged)\n\n| setting | A | B |\n"
          "| --- | --- | --- |\n";
    for (const auto& m : c.metrics)
      if (m.setting) md += fmt::format("| `{}` | {} | {} |\n", md_cell(label(c, m)), g(m.a), g(m.b));
  }
  if (!c.notes.empty()) {
    md += "\n## Notes\n\n";
    for (const auto& note : c.notes) md += fmt::format("- {}\n", md_cell(note));
  }
  const bool any_plot = !plan["profiles"].empty() || !plan["series"].empty() || !plan["fields"].empty() ||
                        !plan["sizes"].empty();
  if (any_plot) {
    md += "\n## Plots\n\n";
    if (!pngs_drawn)
      md += "The plot tool failed (see the terminal); compare_plots.json says what it was to draw.\n\n";
    auto section = [&](const char* key, const char* title) {
      if (plan[key].empty()) return;
      md += fmt::format("### {}\n\n", title);
      for (const auto& p : plan[key]) {
        const std::string name = p["row"].get<std::string>().empty()
                                     ? p["name"].get<std::string>()
                                     : fmt::format("{}/{}", p["row"].get<std::string>(), p["name"].get<std::string>());
        md += fmt::format("![{}]({})\n\n", name, p["png"].get<std::string>());
      }
    };
    section("profiles", "Profiles: A and B on the same axes");
    section("fields", "Fields: A, B and the difference map A - B");
    section("sizes", "Avalanche sizes");
    section("series", "Time series (judged sample by sample only by a regression set such as identical.toml; otherwise compared through their means)");
  }
  return md;
}

void write_report(const Comparison& c, const ToleranceSet& set, const std::string& dir, const PlotRunner& plots) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(fmt::format("--report {}: exists and is not a directory", dir));
  fs::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("--report {}: cannot create: {}", dir, ec.message()));
  const json plan = write_plot_plan(c, dir);
  const std::string plan_path = (fs::path(dir) / "compare_plots.json").string();
  write_atomic_text(plan_path, plan.dump(1) + "\n");
  bool drawn = true;
  const bool any_plot = !plan["profiles"].empty() || !plan["series"].empty() || !plan["fields"].empty() ||
                        !plan["sizes"].empty();
  if (plots && any_plot) drawn = plots(plan_path) == 0;
  if (!plots) drawn = false;
  write_atomic_text((fs::path(dir) / "REPORT.md").string(), markdown_report(c, set, plan, drawn));
  write_verdict((fs::path(dir) / "verdict.json").string(), verdict_record(c, set));
}

}  // namespace hopper
