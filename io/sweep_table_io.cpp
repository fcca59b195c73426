#include "io/sweep_table_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/input_error.hpp"
#include "io/atomic_file.hpp"
#include "io/json_file.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json pool_json(const ReplicaPool& p) {
  return {{"replicas", p.replicas},       {"mean", json_number(p.mean)},
          {"se_between", json_number(p.se_between)}, {"block_err", json_number(p.block_err)},
          {"err", json_number(p.err)},     {"error_used", p.error_used},
          {"chi2", json_number(p.chi2)},   {"ndf", p.ndf},
          {"p_value", json_number(p.p_value)}};
}

double num_at(const json& r, const char* k);

ReplicaPool read_pool(const json& j) {
  ReplicaPool p;
  p.replicas = j.value("replicas", 0);
  p.mean = num_at(j, "mean"), p.se_between = num_at(j, "se_between"), p.block_err = num_at(j, "block_err");
  p.err = num_at(j, "err"), p.error_used = j.value("error_used", std::string(kErrorNone));
  p.chi2 = num_at(j, "chi2"), p.ndf = j.value("ndf", 0), p.p_value = num_at(j, "p_value");
  return p;
}

json row_json(const SweepTableRow& r) {
  json j = {{"name", r.name},
          {"engine", r.engine},
          {"dir", r.dir},
          {"results", r.results},
          {"ok", r.ok},
          {"error", r.error},
          {"overrides", r.overrides},
          {"outlet_mm", r.outlet_mm},
          {"big_mass_fraction", r.big_mass_fraction},
          {"size_ratio", r.size_ratio},
          {"seed", r.seed},
          {"flow_mS_per_s", json_number(r.flow)},
          {"flow_err", json_number(r.flow_err)},
          {"steady", r.steady},
          {"clogged", r.clogged},
          {"key_area_flow_mS_per_s", json_number(r.key_area_flow)},
          {"key_area_flow_err", json_number(r.key_area_flow_err)},
          {"key_area_packing", json_number(r.key_area_packing)},
          {"key_area_vn_m_s", json_number(r.key_area_vn)},
          {"critical_height_mm", json_number(r.critical_height_mm)},
          {"critical_height_err_mm", json_number(r.critical_height_err_mm)},
          {"bulk_packing", json_number(r.bulk_packing)},
          {"wall_s", json_number(r.wall_s)},
          {"critical_height_kind", r.critical_height_kind},
          {"missing", r.missing},
          {"point", r.point},
          {"replica", r.replica},
          {"point_flow", pool_json(r.point_flow)},
          {"point_key_area_flow", pool_json(r.point_key_area_flow)}};
  if (!r.adaptive_stop.empty())
    j["adaptive"] = {{"quantity", r.adaptive_quantity}, {"target", r.adaptive_target},
                     {"max", r.adaptive_max},           {"runs", r.adaptive_runs},
                     {"replicas", r.adaptive_replicas}, {"rel_err", json_number(r.adaptive_rel_err)},
                     {"stopped", r.adaptive_stop}};
  return j;
}

bool any_adaptive(const std::vector<SweepTableRow>& rows) {
  return std::any_of(rows.begin(), rows.end(), [](const auto& r) { return !r.adaptive_stop.empty(); });
}

// A CSV cell: empty for an absent number (its reason is in the `missing` column).
std::string csv_num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }

// A CSV text cell, quoted when it holds a comma, a quote or a line break (RFC 4180).
std::string csv_text(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_pool(const ReplicaPool& p) {
  return fmt::format("{},{},{},{},{},{},{},{},{}", p.replicas, csv_num(p.mean), csv_num(p.se_between),
                     csv_num(p.block_err), csv_num(p.err), p.error_used, csv_num(p.chi2), p.ndf, csv_num(p.p_value));
}

std::string csv_pool_head(const std::string& q) {
  std::string h;
  for (const char* c : {"replicas", "mean", "se_between", "block_err", "err", "error_used", "chi2", "ndf", "p"})
    h += fmt::format("{}_{},", q, c);
  return h;
}

std::string missing_text(const SweepTableRow& r) {
  std::string out;
  for (const auto& [k, why] : r.missing) out += fmt::format("{}{}: {}", out.empty() ? "" : "; ", k, why);
  return out;
}

// A Markdown number cell: the value, or why there is none.
std::string md_cell(const SweepTableRow& r, const char* key, double v, const char* f) {
  if (std::isfinite(v)) return fmt::format(fmt::runtime(f), v);
  const auto m = r.missing.find(key);
  return m == r.missing.end() ? std::string("-") : "- (" + m->second + ")";
}

std::string md_estimate(const SweepTableRow& r, const char* key, const char* err_key, double v, double e) {
  if (!std::isfinite(v)) return md_cell(r, key, v, "");
  if (std::isfinite(e)) return fmt::format("{:.1f} +- {:.1f}", v, e);
  return fmt::format("{:.1f} {}", v, md_cell(r, err_key, e, ""));
}

// H_c: a lower bound as ">= 147.5", never "+- 0".
std::string md_critical_height(const SweepTableRow& r) {
  if (r.critical_height_kind == "lower_bound" && std::isfinite(r.critical_height_mm))
    return fmt::format(">= {:.1f}", r.critical_height_mm);
  return md_estimate(r, "critical_height_mm", "critical_height_err_mm", r.critical_height_mm, r.critical_height_err_mm);
}

double num_at(const json& r, const char* k) { return r.contains(k) ? number_or_nan(r[k]) : NAN; }

// A pooled estimate: "12.3 +- 0.4 (between_replicas)".
std::string md_pool(const ReplicaPool& p) {
  if (!std::isfinite(p.mean)) return "-";
  if (!std::isfinite(p.err)) return fmt::format("{:.1f} (no error bar)", p.mean);
  return fmt::format("{:.1f} +- {:.1f} ({})", p.mean, p.err, p.error_used);
}

std::string md_num(double v, const char* f) { return std::isfinite(v) ? fmt::format(fmt::runtime(f), v) : "-"; }

bool any_adaptive(const std::vector<SweepTableRow>& rows);

// Adaptive replicas: each point's piles, its relative error and why it stopped; the last line
// how many met the target.
std::string md_adaptive(const std::vector<SweepTableRow>& rows) {
  const SweepTableRow& f = *std::find_if(rows.begin(), rows.end(), [](const auto& r) { return !r.adaptive_stop.empty(); });
  std::string md = fmt::format(
      "\nAdaptive replicas: piles added one at a time until the pooled relative error of {} is at most {:g} "
      "(with at least 3 replicas), or {} runs per point (clogged or unsteady runs count toward the cap, not toward "
      "N).\n\n| point | replicas used | runs | rel. error | stopped |\n| --- | --- | --- | --- | --- |\n",
      f.adaptive_quantity, f.adaptive_target, f.adaptive_max);
  std::set<std::string> seen;
  for (const auto& r : rows) {
    if (r.adaptive_stop.empty() || !seen.insert(r.point).second) continue;
    md += fmt::format("| {} | {} | {} | {} | {} |\n", r.point, r.adaptive_replicas, r.adaptive_runs,
                      md_num(r.adaptive_rel_err, "{:.4f}"), r.adaptive_stop);
  }
  return md + "\n" + adaptive_summary(rows) + "\n";
}

// The points of a sweep with replicas, once each (their first row), in the rows' order.
std::string md_points(const std::vector<SweepTableRow>& rows) {
  std::string md =
      "\n| point | engine | D (mm) | X_B | gamma | piles | Q (m_S/s) pooled | SE between | block err | chi2/ndf | p "
      "| key-area Q pooled |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::map<std::string, int> made;  // the point's rows: its piles, pooled or not
  for (const auto& r : rows) ++made[r.point];
  std::set<std::string> seen;
  for (const auto& r : rows) {
    if (!seen.insert(r.point).second) continue;
    const ReplicaPool& q = r.point_flow;
    const std::string chi = q.ndf > 0 ? fmt::format("{:.2f}/{}", q.chi2, q.ndf) : "-";
    md += fmt::format("| {} | {} | {:g} | {:g} | {:g} | {} | {} | {} | {} | {} | {} | {} |\n", r.point, r.engine,
                      r.outlet_mm, r.big_mass_fraction, r.size_ratio, fmt::format("{} of {}", q.replicas, made[r.point]),
                      md_pool(q),
                      md_num(q.se_between, "{:.2f}"), md_num(q.block_err, "{:.2f}"), chi,
                      md_num(q.p_value, "{:.3g}"), md_pool(r.point_key_area_flow));
  }
  return md +
         "\nPooled errors (docs/physics.md §6.11): between_replicas = s/sqrt(N) over the piles; block_floor = the "
         "mean block error / sqrt(N), where it is larger; chi2 tests the piles against their block errors (p < 0.01: "
         "they scatter more than one run's error bar says). Clogged, unsteady and unfinished replicas are left out.\n";
}

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

}  // namespace

std::string sweep_table_json(const std::vector<SweepTableRow>& rows) {
  json t = json::array();
  for (const auto& r : rows) t.push_back(row_json(r));
  return t.dump(1) + "\n";
}

std::string sweep_table_csv(const std::vector<SweepTableRow>& rows) {
  std::string csv =
      "name,engine,ok,outlet_mm,big_mass_fraction,size_ratio,seed,flow_mS_per_s,flow_err,steady,clogged,"
      "key_area_flow_mS_per_s,key_area_flow_err,key_area_packing,key_area_vn_m_s,critical_height_mm,"
      "critical_height_err_mm,critical_height_kind,bulk_packing,wall_s,point,replica," +
      csv_pool_head("point_flow") + csv_pool_head("point_key_area_flow") + "missing,dir";
  const bool adaptive = any_adaptive(rows);  // its columns last, and only then: fixed-N tables as before
  csv += adaptive ? ",adaptive_quantity,adaptive_target,adaptive_max,adaptive_runs,adaptive_replicas,"
                    "adaptive_rel_err,adaptive_stop\n"
                  : "\n";
  for (const auto& r : rows) {
    csv += fmt::format("{},{},{},{:g},{:g},{:g},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                       csv_text(r.name),
                       r.engine, r.ok, r.outlet_mm, r.big_mass_fraction, r.size_ratio, r.seed, csv_num(r.flow),
                       csv_num(r.flow_err), r.steady, r.clogged, csv_num(r.key_area_flow), csv_num(r.key_area_flow_err),
                       csv_num(r.key_area_packing), csv_num(r.key_area_vn), csv_num(r.critical_height_mm),
                       csv_num(r.critical_height_err_mm), r.critical_height_kind, csv_num(r.bulk_packing),
                       csv_num(r.wall_s), csv_text(r.point), r.replica, csv_pool(r.point_flow),
                       csv_pool(r.point_key_area_flow), csv_text(missing_text(r)), csv_text(r.dir));
    if (adaptive)
      csv.insert(csv.size() - 1, fmt::format(",{},{},{},{},{},{},{}", r.adaptive_quantity, csv_num(r.adaptive_target),
                                             r.adaptive_max, r.adaptive_runs, r.adaptive_replicas,
                                             csv_num(r.adaptive_rel_err), r.adaptive_stop));
  }
  return csv;
}

std::string sweep_table_markdown(const std::vector<SweepTableRow>& rows, const std::vector<BeverlooTableLine>& fits) {
  std::string md = "| run | engine | D (mm) | X_B | gamma | Q (m_S/s) | steady | key-area Q | phi_key | H_c (mm) |\n"
                   "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows)
    md += r.ok ? fmt::format("| {} | {} | {:g} | {:g} | {:g} | {} | {} | {} | {} | {} |\n", r.name, r.engine,
                             r.outlet_mm, r.big_mass_fraction, r.size_ratio,
                             md_estimate(r, "flow_mS_per_s", "flow_err", r.flow, r.flow_err),
                             r.clogged ? "CLOGGED" : r.steady ? "yes" : "no",
                             md_estimate(r, "key_area_flow_mS_per_s", "key_area_flow_err", r.key_area_flow,
                                         r.key_area_flow_err),
                             md_cell(r, "key_area_packing", r.key_area_packing, "{:.3f}"), md_critical_height(r))
               : fmt::format("| {} | {} | {:g} | {:g} | {:g} | not done: {} | | | | |\n", r.name, r.engine,
                             r.outlet_mm, r.big_mass_fraction, r.size_ratio,
                             r.error.empty() ? "no results" : r.error.substr(0, 80));
  const bool replicas =
      any_adaptive(rows) || std::any_of(rows.begin(), rows.end(), [](const auto& r) { return r.replica > 0; });
  md += replicas ? md_points(rows) + (any_adaptive(rows) ? md_adaptive(rows) : "")
                 : "\nErrors: one pile per point, so every error bar is a run's block error, which misses the "
                   "pile-to-pile scatter (`replicas = N` in the sweep file measures it).\n";
  const bool fitted = std::any_of(fits.begin(), fits.end(), [](const auto& l) { return l.failed.empty(); });
  if (!fitted) return md;
  md += "\n| engine | X_B | gamma | d (mm) | C | k | k 95 % (profile) | chi2/ndf | p | errors | n (free exponent) | "
        "excluded |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [b, failed] : fits) {
    if (!failed.empty()) {
      md += fmt::format("| {} | {:g} | {:g} | | fit failed: {} | | | | | | | |\n", b.engine, b.x_b, b.size_ratio,
                        failed);
      continue;
    }
    std::string exs;
    for (const auto& e : b.excluded) exs += fmt::format("{:g} mm ({}) ", e.outlet_mm, e.reason);
    const std::string n = b.free_exponent ? fmt::format("{:.2f} +- {:.2f}", b.free_exponent->n, b.free_exponent->n_err)
                                          : std::string("-");
    const auto bound = [](double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("open"); };
    const std::string prof =
        std::isfinite(b.k_profile) ? fmt::format("[{}, {}]", bound(b.k_lo), bound(b.k_hi)) : std::string("-");
    md += fmt::format(
        "| {} | {:g} | {:g} | {:.3f} | {:.4g} +- {:.2g} | {:.3f} +- {:.3f} | {} | {:.2f}/{} | {} | {} | {} | {} |\n",
        b.engine, b.x_b, b.size_ratio, b.d_mm, b.c, b.c_err, b.k, b.k_err, prof, b.chi2, b.ndf,
        md_num(b.p_value, "{:.3g}"), b.error_used.empty() ? "-" : b.error_used, n, exs);
  }
  md += "\n";
  for (const auto& [b, failed] : fits)
    if (failed.empty()) md += beverloo_summary(b) + "\n";
  return md;
}

std::string write_sweep_table(const std::string& dir, const std::vector<SweepTableRow>& rows,
                              const std::vector<BeverlooTableLine>& fits) {
  write_atomic_text(dir + "/table.json", sweep_table_json(rows));
  write_atomic_text(dir + "/table.csv", sweep_table_csv(rows));
  std::vector<BeverlooFitRecord> fitted;
  for (const auto& l : fits)
    if (l.failed.empty()) fitted.push_back(l.fit);
  if (!fitted.empty()) write_beverloo(dir + "/beverloo.json", fitted);
  const std::string md = sweep_table_markdown(rows, fits);
  write_atomic_text(dir + "/table.md", md);
  return md;
}

std::string adaptive_summary(const std::vector<SweepTableRow>& rows) {
  std::set<std::string> seen;
  int points = 0, met = 0, cap = 0;
  const SweepTableRow* first = nullptr;
  for (const auto& r : rows) {
    if (r.adaptive_stop.empty() || !seen.insert(r.point).second) continue;
    if (!first) first = &r;
    ++points, met += r.adaptive_stop == "target", cap += r.adaptive_stop == "cap";
  }
  if (!first) return "";
  return fmt::format("adaptive replicas: {} of {} points met the target {:g} (relative pooled error of {}); {} "
                     "stopped at the cap of {} runs{}",
                     met, points, first->adaptive_target, first->adaptive_quantity, cap, first->adaptive_max,
                     met + cap < points ? fmt::format(", {} not finished", points - met - cap) : "");
}

ReplicaPool one_pile_pool(double value, double block_err) {
  ReplicaPool p;
  if (!std::isfinite(value)) return p;
  p.replicas = 1, p.mean = value, p.block_err = block_err, p.err = block_err;
  p.error_used = std::isfinite(block_err) ? kErrorOnePile : kErrorNone;
  return p;
}

std::string table_relative(const std::string& table_dir, const std::string& run_dir) {
  const fs::path rel = fs::path(run_dir).lexically_normal().lexically_relative(fs::path(table_dir).lexically_normal());
  if (!rel.empty() && !rel.native().starts_with("..")) return rel.generic_string();
  std::error_code ec;
  const fs::path abs = fs::absolute(run_dir, ec);  // outside the table's folder: as an absolute path
  return ec ? run_dir : abs.lexically_normal().generic_string();
}

fs::path resolve_run_dir(const fs::path& study_dir, const std::string& given) {
  const fs::path p(given);
  const fs::path base = p.filename().empty() ? p.parent_path().filename() : p.filename();
  std::vector<fs::path> candidates;
  if (p.is_relative()) candidates.push_back(study_dir / p);
  candidates.push_back(study_dir / base);
  candidates.push_back(study_dir / "runs" / base);
  candidates.push_back(p);
  for (const auto& c : candidates)
    if (present(c)) return c.lexically_normal();
  return (p.is_relative() ? study_dir / p : p).lexically_normal();
}

std::vector<SweepTableRow> read_sweep_table(const std::string& path) {
  const fs::path file = fs::is_directory(path) ? fs::path(path) / "table.json" : fs::path(path);
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const json t = read_json_file(file.string(), "the sweep table");
  if (!t.is_array())
    throw InputError(fmt::format("{}: expected an array of rows {{name, dir, results, ...}} (io/sweep_table_io.hpp)",
                                 file.string()));
  std::vector<SweepTableRow> rows;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const json& r = t[i];
    if (!r.is_object() || !r.contains("name") || !r["name"].is_string())
      throw InputError(fmt::format("{}: row {}: needs a string \"name\"", file.string(), i));
    SweepTableRow w;
    w.name = r["name"].get<std::string>();
    const bool has_dir = r.contains("dir") && r["dir"].is_string();
    const bool has_results = r.contains("results") && r["results"].is_string();
    if (!has_dir && !has_results)
      throw InputError(fmt::format("{}: row {} ({}): needs \"results\" or \"dir\" (strings)", file.string(), i, w.name));
    try {
      // The run directory first; "results" only where it is found as written (a results
      // file elsewhere than DIR/results.json).
      const fs::path rd = resolve_run_dir(dir, has_dir ? r["dir"].get<std::string>()
                                                       : fs::path(r["results"].get<std::string>()).parent_path().string());
      w.dir = rd.string();
      w.results = (rd / "results.json").string();
      if (has_results) {
        const fs::path given(r["results"].get<std::string>());
        const fs::path under = given.is_relative() ? dir / given : given;
        if (!present(w.results) && present(under)) w.results = under.lexically_normal().string();
      }
      w.engine = r.value("engine", "");
      w.ok = r.value("ok", true), w.error = r.value("error", "");
      w.overrides = r.value("overrides", std::vector<std::string>{});
      w.outlet_mm = num_at(r, "outlet_mm"), w.big_mass_fraction = num_at(r, "big_mass_fraction");
      w.size_ratio = num_at(r, "size_ratio"), w.seed = r.value("seed", std::uint64_t(0));
      w.flow = num_at(r, "flow_mS_per_s"), w.flow_err = num_at(r, "flow_err");
      w.steady = r.value("steady", false), w.clogged = r.value("clogged", false);
      w.key_area_flow = num_at(r, "key_area_flow_mS_per_s"), w.key_area_flow_err = num_at(r, "key_area_flow_err");
      w.key_area_packing = num_at(r, "key_area_packing"), w.key_area_vn = num_at(r, "key_area_vn_m_s");
      w.critical_height_mm = num_at(r, "critical_height_mm");
      w.critical_height_err_mm = num_at(r, "critical_height_err_mm");
      w.bulk_packing = num_at(r, "bulk_packing"), w.wall_s = num_at(r, "wall_s");
      w.critical_height_kind = r.value("critical_height_kind", "");
      w.missing = r.value("missing", std::map<std::string, std::string>{});
      // Before replicas: each row its own point of one pile.
      w.point = r.value("point", w.name), w.replica = r.value("replica", 0);
      const bool usable = w.ok && !w.clogged && w.steady;  // what the writer pools
      w.point_flow = r.contains("point_flow") ? read_pool(r["point_flow"])
                     : usable                 ? one_pile_pool(w.flow, w.flow_err)
                                              : ReplicaPool{};
      w.point_key_area_flow = r.contains("point_key_area_flow") ? read_pool(r["point_key_area_flow"])
                              : usable ? one_pile_pool(w.key_area_flow, w.key_area_flow_err)
                                       : ReplicaPool{};
      if (r.contains("adaptive") && r["adaptive"].is_object()) {
        const json& a = r["adaptive"];
        w.adaptive_stop = a.value("stopped", ""), w.adaptive_quantity = a.value("quantity", "");
        w.adaptive_target = num_at(a, "target"), w.adaptive_rel_err = num_at(a, "rel_err");
        w.adaptive_runs = a.value("runs", 0), w.adaptive_replicas = a.value("replicas", 0);
        w.adaptive_max = a.value("max", 0);
      }
    } catch (const json::exception& e) {
      throw InputError(fmt::format("{}: row {} ({}): {}", file.string(), i, w.name, e.what()));
    }
    rows.push_back(std::move(w));
  }
  return rows;
}

}  // namespace hopper
