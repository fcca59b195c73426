#include "compare/sweep_tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>

#include "core/input_error.hpp"
#include "io/beverloo_io.hpp"
#include "io/clog_study_io.hpp"
#include "io/results_json.hpp"
#include "io/sweep_table_io.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;

struct Row {
  std::string name;
  fs::path results;
};

// A sweep's table rows; none for a clogging study.
std::vector<SweepTableRow> table_rows(const fs::path& dir) {
  if (!fs::is_regular_file(dir / "table.json")) return {};
  return read_sweep_table((dir / "table.json").string());
}

std::vector<Row> read_rows(const fs::path& dir) {
  std::vector<Row> rows;
  if (fs::is_regular_file(dir / "table.json")) {
    for (const auto& r : read_sweep_table((dir / "table.json").string())) rows.push_back({r.name, r.results});
  } else {
    for (const auto& r : read_clog_study((dir / "clogging_study.json").string()).rows)
      rows.push_back({r.name, fs::path(r.dir) / "results.json"});
  }
  return rows;
}

Estimate fit_estimate(double value, double err, const char* unit) {
  Estimate e;  // blocks 0: the normal limit
  e.mean = value, e.stderr_ = err, e.unit = unit;
  return e;
}

// A point's pooled estimate as compare_estimate takes it: a between-replica error has N - 1
// degrees of freedom (blocks = N), a block error (floor or one pile) the normal limit.
Estimate pool_estimate(const ReplicaPool& p, const char* unit) {
  Estimate e;
  e.mean = p.mean, e.stderr_ = p.err, e.unit = unit;
  e.blocks = p.error_used == std::string(kErrorBetween) ? p.replicas : 0;
  return e;
}

std::string pool_text(const ReplicaPool& p) {
  return fmt::format("{} ({} pile{})", p.error_used, p.replicas, p.replicas == 1 ? "" : "s");
}

// Sweeps with replicas: every point in both tables has its pooled Q and key-area Q compared
// with the pooled error (io/replica_pool_record.hpp), metrics "point.flow_rate" and
// "point.key_area_flow_rate" of row "point <name>"; the test line says which error each
// side used. The runs themselves are compared too (replica r against replica r, their
// block errors: the same pile in a regression), as information (compare_sweeps). Without replicas on either side the
// points are the runs, already compared: a note says their errors are block errors.
void compare_points(const std::vector<SweepTableRow>& ta, const std::vector<SweepTableRow>& tb, Comparison& out) {
  auto has_replicas = [](const std::vector<SweepTableRow>& t) {
    // A point's runs are named POINT_rK (also an adaptive point that ended with one pile).
    return std::any_of(t.begin(), t.end(), [](const SweepTableRow& r) { return r.point != r.name; });
  };
  if (!has_replicas(ta) && !has_replicas(tb)) {
    if (!ta.empty() && !tb.empty())
      out.notes.push_back("sweeps of one pile per point: Q compared with each run's block error, which misses the "
                          "pile-to-pile scatter (replicas = N in the sweep file measures it)");
    return;
  }
  std::map<std::string, const SweepTableRow*> pb;
  for (const auto& r : tb) pb.emplace(r.point, &r);
  std::set<std::string> seen;
  int compared = 0;
  std::map<std::string, int> kinds_a, kinds_b;  // the outlet Q's errors, for the note
  for (const auto& r : ta) {
    if (!seen.insert(r.point).second) continue;
    const auto it = pb.find(r.point);
    if (it == pb.end()) continue;  // its runs are noted as in A only
    const SweepTableRow& o = *it->second;
    ++kinds_a[r.point_flow.error_used], ++kinds_b[o.point_flow.error_used];
    for (const auto& [name, a, b] : {std::tuple{"point.flow_rate", &r.point_flow, &o.point_flow},
                                     std::tuple{"point.key_area_flow_rate", &r.point_key_area_flow,
                                                &o.point_key_area_flow}}) {
      if (a->replicas == 0 && b->replicas == 0) continue;  // neither measured it
      Metric m = compare_estimate(name, pool_estimate(*a, "m_S/s"), pool_estimate(*b, "m_S/s"));
      m.row = "point " + r.point;
      m.test += fmt::format("{}pooled errors: A {}, B {}", m.test.empty() ? "" : "; ", pool_text(*a), pool_text(*b));
      out.metrics.push_back(std::move(m));
    }
    ++compared;
  }
  auto kinds = [](const std::map<std::string, int>& k) {
    std::string s;
    for (const auto& [kind, n] : k) s += fmt::format("{}{} x {}", s.empty() ? "" : ", ", kind, n);
    return s;
  };
  out.notes.push_back(fmt::format("{} sweep points: pooled Q compared with each point's pooled error (docs/physics.md "
                                  "§6.11); A: {}; B: {}",
                                  compared, kinds(kinds_a), kinds(kinds_b)));
}

// Each fit group in both files: C and k; a group in one only is noted.
void compare_beverloo(const fs::path& fa, const fs::path& fb, Comparison& out) {
  std::map<std::string, BeverlooFitRecord> b;
  for (auto& f : read_beverloo(fb.string())) b.emplace(f.group(), std::move(f));
  std::set<std::string> seen;
  for (const auto& a : read_beverloo(fa.string())) {
    const std::string g = a.group();
    seen.insert(g);
    const auto it = b.find(g);
    if (it == b.end()) {
      out.notes.push_back(fmt::format("Beverloo fit {}: in A ({}) only", g, fa.string()));
      continue;
    }
    const BeverlooFitRecord& o = it->second;
    const std::string row = fmt::format("beverloo {}", g);
    for (Metric m : {compare_estimate("beverloo.C", fit_estimate(a.c, a.c_err, kBeverlooCUnit),
                                      fit_estimate(o.c, o.c_err, kBeverlooCUnit)),
                     compare_estimate("beverloo.k", fit_estimate(a.k, a.k_err, "d"), fit_estimate(o.k, o.k_err, "d"))}) {
      m.row = row;
      if (!a.error_used.empty() || !o.error_used.empty())  // the points' errors the fits were weighted by
        m.test += fmt::format("; fit weights: A {}, B {}", a.error_used.empty() ? "block errors (older file)" : a.error_used,
                              o.error_used.empty() ? "block errors (older file)" : o.error_used);
      out.metrics.push_back(std::move(m));
    }
  }
  for (const auto& [g, f] : b)
    if (!seen.contains(g)) out.notes.push_back(fmt::format("Beverloo fit {}: in B ({}) only", g, fb.string()));
}

}  // namespace

bool is_sweep_dir(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && (fs::is_regular_file(fs::path(path) / "table.json", ec) ||
                                        fs::is_regular_file(fs::path(path) / "clogging_study.json", ec));
}

void compare_sweeps(const std::string& dir_a, const std::string& dir_b, Comparison& out) {
  const auto rows_a = read_rows(dir_a), rows_b = read_rows(dir_b);
  // Replica runs (a point of N >= 2 piles, in either table: its rows are named POINT_rK, not
  // the point): their metrics are information, the point's pooled ones judge.
  std::map<std::string, std::string> replica_of;
  for (const auto* t : {&dir_a, &dir_b})
    for (const auto& r : table_rows(*t))
      if (r.point != r.name) replica_of.emplace(r.name, r.point);
  int replica_runs = 0;
  std::map<std::string, fs::path> by_name_b;
  for (const auto& r : rows_b) by_name_b[r.name] = r.results;
  std::set<std::string> in_a;
  for (const auto& ra : rows_a) {
    in_a.insert(ra.name);
    const auto it = by_name_b.find(ra.name);
    if (it == by_name_b.end()) {
      out.notes.push_back(fmt::format("row {}: in A ({}) only", ra.name, dir_a));
      continue;
    }
    RunData a{read_results(ra.results.string()), ra.results.parent_path()};
    RunData b{read_results(it->second.string()), it->second.parent_path()};
    if (out.engine_a.empty()) out.engine_a = a.results.engine, out.engine_b = b.results.engine;
    const std::size_t first = out.metrics.size();
    compare_runs(a, b, ra.name, out);
    if (const auto rep = replica_of.find(ra.name); rep != replica_of.end()) {
      for (std::size_t k = first; k < out.metrics.size(); ++k) out.metrics[k].replica_of = rep->second;
      ++replica_runs;
    }
  }
  if (replica_runs > 0)
    out.notes.push_back(fmt::format("{} replica runs: their flow rates (each with its own block error) are information "
                                    "only; each point's pooled Q and key-area Q (rows \"point NAME\") judge them "
                                    "(docs/physics.md §6.11)",
                                    replica_runs));
  for (const auto& rb : rows_b)
    if (!in_a.contains(rb.name)) out.notes.push_back(fmt::format("row {}: in B ({}) only", rb.name, dir_b));
  compare_points(table_rows(dir_a), table_rows(dir_b), out);

  const fs::path ba = fs::path(dir_a) / "beverloo.json", bb = fs::path(dir_b) / "beverloo.json";
  if (fs::exists(ba) && fs::exists(bb)) {
    compare_beverloo(ba, bb, out);
  } else if (fs::exists(ba) != fs::exists(bb)) {
    out.notes.push_back(fmt::format("beverloo.json in {} only: C and k not compared", fs::exists(ba) ? dir_a : dir_b));
  }
}

}  // namespace hopper
