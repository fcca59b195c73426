#include "study/clog_study.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "measure/avalanche_stats.hpp"

namespace hopper {

std::vector<std::string> clog_study_base(const ClogStudy& st) {
  return {"clog.unclog=remove_arch", fmt::format("clog.avalanches={}", st.avalanches),
          fmt::format("run.duration_s={:g}", st.cap_s)};
}

std::vector<SweepRow> clog_study_rows(const ClogStudy& st, const std::string& scene_path,
                                      const std::vector<std::string>& base) {
  std::vector<SweepRow> rows;
  for (const auto& engine : st.engines)
    for (double xb : st.mixtures) {
      auto ov = base;
      ov.push_back(fmt::format("grains.big_mass_fraction={:g}", xb));
      const Scene s = read_scene(scene_path, ov);
      const double d_m = xb * s.big_diameter() + (1 - xb) * s.grains.small_diameter_m;
      for (double r : st.ratios) {
        SweepRow row;
        row.name = fmt::format("{}_xb{:g}_r{:g}", engine, xb, r);
        row.engine = engine;
        row.overrides = {fmt::format("grains.big_mass_fraction={:g}", xb),
                         fmt::format("hopper.outlet_mm={:.6g}", r * d_m * 1e3)};
        rows.push_back(row);
      }
    }
  return rows;
}

namespace {
double val(const Measurement& m, const char* k) {
  const auto it = m.values.find(k);
  return it == m.values.end() ? NAN : it->second;
}
// The statistics again from the sizes (the runs' own values may predate a fix).
Measurement with_stats(Measurement m) {
  std::vector<std::int64_t> sizes = m.extra.value("avalanche_sizes", std::vector<std::int64_t>{});
  try {
    const AvalancheSummary s = summarize_avalanches(sizes);
    m.values["mean_size"] = s.mean_size, m.values["size_sd"] = s.size_sd;
    m.values["mean_size_ci_lower"] = s.mean_ci.lower, m.values["mean_size_ci_upper"] = s.mean_ci.upper;
    m.values["mean_size_rel_error"] = 0.5 * (s.mean_ci.upper - s.mean_ci.lower) / s.mean_size;
    m.values["clog_probability_per_grain"] = s.clog_probability_per_grain.estimate;
    m.values["clog_probability_per_grain_lower"] = s.clog_probability_per_grain.lower;
    m.values["clog_probability_per_grain_upper"] = s.clog_probability_per_grain.upper;
  } catch (const std::invalid_argument&) {
  }
  return m;
}
nlohmann::json finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

std::string summarize_clog_study(const std::vector<SweepRun>& runs, const std::string& out_dir) {
  nlohmann::json rows = nlohmann::json::array(), fits = nlohmann::json::array();
  std::map<std::pair<std::string, double>, std::vector<MeanSizePoint>> groups;
  std::string md = "| run | D/d | avalanches | clogs | <s> (grains) | 95 % CI | rel. err | tail s_tail | p_clog/grain "
                   "| flow (m_S/s) | wall s / avalanche | stopped at |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (!r.ok && !r.reused) continue;
    const auto it = r.results.measurements.find("clogging");
    if (it == r.results.measurements.end()) continue;
    const Measurement m = with_stats(it->second);
    char engine[32] = {};
    double xb = NAN, ratio = NAN;
    if (std::sscanf(r.row.name.c_str(), "%31[a-z0-9]_xb%lf_r%lf", engine, &xb, &ratio) != 3) continue;
    const double n = val(m, "avalanches"), mean = val(m, "mean_size"), sd = val(m, "size_sd");
    const double clogs = val(m, "clogs");
    // The measured phase's wall time adds up over resumes; wall_s is the last process's only.
    const double wall = std::max(r.results.timing.measured_wall_s, r.results.timing.wall_s);
    const double wall_per = wall / std::max(1.0, clogs);
    // Why the run stopped: N avalanches, the target error on <s>, or the cap on simulated time.
    double target = 0;
    try {
      target = parse_scene(r.results.scene.resolved_toml, r.row.name).clog.target_rel_error;
    } catch (const InputError&) {
    }
    const double rel = val(m, "mean_size_rel_error");
    const char* stop = n >= val(m, "target_avalanches")                  ? "N"
                       : target > 0 && n >= 10 && rel <= target + 1e-12 ? "target"
                                                                          : "cap";
    const Estimate& f = r.results.outlet_flow();
    rows.push_back({{"name", r.row.name}, {"engine", engine}, {"big_mass_fraction", xb}, {"d_over_dm", ratio},
                    {"avalanches", n}, {"clogs", clogs}, {"mean_size", finite(mean)},
                    {"mean_size_ci", {finite(val(m, "mean_size_ci_lower")), finite(val(m, "mean_size_ci_upper"))}},
                    {"mean_size_stderr", finite(sd / std::sqrt(n))}, {"rel_error", finite(val(m, "mean_size_rel_error"))},
                    {"tail_scale", finite(val(m, "tail_scale"))}, {"tail_scale_err", finite(val(m, "tail_scale_err"))},
                    {"clog_probability_per_grain", finite(val(m, "clog_probability_per_grain"))},
                    {"clog_probability_ci", {finite(val(m, "clog_probability_per_grain_lower")),
                                             finite(val(m, "clog_probability_per_grain_upper"))}},
                    {"flow_rate_mS_per_s", finite(f.mean)}, {"wall_s", wall},
                    {"sim_s", r.results.timing.measured_sim_s}, {"wall_per_avalanche_s", wall_per},
                    {"reached_target", std::string(stop) != "cap"}, {"stopped_at", stop},
                    {"avalanche_sizes", m.extra.value("avalanche_sizes", nlohmann::json::array())}});
    md += fmt::format("| {} | {:g} | {:g} | {:g} | {} | {} | {} | {} | {} | {:.0f} | {:.1f} | {} |\n", r.row.name, ratio, n,
                      clogs, std::isfinite(mean) ? fmt::format("{:.1f}", mean) : "-",
                      std::isfinite(mean) ? fmt::format("[{:.1f}, {:.1f}]", val(m, "mean_size_ci_lower"),
                                                        val(m, "mean_size_ci_upper"))
                                          : "-",
                      std::isfinite(mean) ? fmt::format("{:.0f} %", 100 * val(m, "mean_size_rel_error")) : "-",
                      std::isfinite(val(m, "tail_scale")) ? fmt::format("{:.1f} +- {:.1f}", val(m, "tail_scale"),
                                                                         val(m, "tail_scale_err"))
                                                           : "-",
                      std::isfinite(mean) ? fmt::format("{:.3g}", val(m, "clog_probability_per_grain")) : "-",
                      f.mean, wall_per, stop);
    if (n >= 2 && mean > 0 && sd > 0) groups[{engine, xb}].push_back({ratio, mean, sd / std::sqrt(n)});
  }
  md += "\n";
  for (const auto& [key, pts] : groups) {
    nlohmann::json fj = {{"engine", key.first}, {"big_mass_fraction", key.second}, {"points", pts.size()}};
    md += fmt::format("**{} X_B = {:g}**: ", key.first, key.second);
    try {
      const MeanSizeLawFits lf = fit_mean_size_laws(pts);
      const auto& p = lf.power_law;
      const auto& e = lf.exponential;
      fj["power_law"] = {{"a", p.a}, {"a_err", p.a_err}, {"r_c", p.r_c}, {"r_c_err", p.r_c_err}, {"gamma", p.gamma},
                         {"gamma_err", p.gamma_err}, {"chi2", p.chi2}, {"ndf", p.ndf}, {"p_value", finite(p.p_value)},
                         {"r_c_at_bound", p.r_c_at_bound}};
      fj["exponential"] = {{"b", e.b}, {"b_err", e.b_err}, {"a", e.a}, {"a_err", e.a_err}, {"chi2", e.chi2},
                           {"ndf", e.ndf}, {"p_value", finite(e.p_value)}};
      fj["summary"] = lf.summary;
      md += lf.summary + "\n\n";  // both fits with their chi^2 and which fits better
    } catch (const std::invalid_argument& ex) {
      fj["error"] = ex.what();
      md += fmt::format("no fit ({})\n\n", ex.what());
    }
    fits.push_back(fj);
  }
  const nlohmann::json out = {{"rows", rows}, {"fits", fits}};
  write_atomic_text(out_dir + "/clogging_study.json", out.dump(1) + "\n");
  write_atomic_text(out_dir + "/clogging_study.md", "# Clogging study\n\n" + md);
  return md;
}

std::string run_clog_study(const ClogStudy& st, SweepOptions o) {
  const auto base = clog_study_base(st);
  o.base.insert(o.base.begin(), base.begin(), base.end());
  const auto rows = clog_study_rows(st, o.scene_path, o.base);
  return summarize_clog_study(run_sweep(o, rows), o.out_dir);
}

}  // namespace hopper
