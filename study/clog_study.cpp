#include "study/clog_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "io/clog_study_io.hpp"
#include "io/sweep_table_io.hpp"
#include "measure/beverloo_fit.hpp"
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
  // Runs from before whole counting (issue 23) may hold avalanches of size 0.
  const bool zeros = std::find(sizes.begin(), sizes.end(), 0) != sizes.end();
  try {
    const AvalancheSummary s = summarize_avalanches(sizes, {}, 0.95, zeros ? 0 : 1);
    m.values["mean_size"] = s.mean_size, m.values["size_sd"] = s.size_sd;
    m.values["mean_size_ci_lower"] = s.mean_ci.lower, m.values["mean_size_ci_upper"] = s.mean_ci.upper;
    m.values["mean_size_ci_clamped"] = s.mean_ci_clamped ? 1 : 0;
    m.values["mean_size_rel_error"] = s.mean_ci_half_width / s.mean_size;
    m.values["clog_probability_per_grain"] = s.clog_probability_per_grain.estimate;
    m.values["clog_probability_per_grain_lower"] = s.clog_probability_per_grain.lower;
    m.values["clog_probability_per_grain_upper"] = s.clog_probability_per_grain.upper;
  } catch (const std::invalid_argument&) {
  }
  return m;
}
// Engine, X_B and D/d from the run itself (its results.json), not from its folder's name:
// D/d to the 6 digits the outlet was set with (clog_study_rows).
bool run_point(const Results& res, const std::string& where, std::string& engine, double& xb, double& ratio) {
  try {
    const Scene s = parse_scene(res.scene.resolved_toml, where);
    engine = res.engine, xb = s.grains.big_mass_fraction;
    const double d_m = mass_mean_diameter(xb, s.grains.small_diameter_m, s.big_diameter());
    ratio = std::stod(fmt::format("{:.6g}", s.hopper.outlet_m / d_m));
    return true;
  } catch (const InputError&) {
    return false;
  }
}
}  // namespace

std::string summarize_clog_study(const std::vector<SweepRun>& runs, const std::string& out_dir) {
  ClogStudyFile study;
  std::map<std::pair<std::string, double>, std::vector<MeanSizePoint>> groups;
  std::string md = "| run | D/d | avalanches | clogs | <s> (grains) | 95 % CI | rel. err | tail s_tail | p_clog/grain "
                   "| flow (m_S/s) | wall s / avalanche | stopped at |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (!r.ok && !r.reused) continue;
    const auto it = r.results.measurements.find("clogging");
    if (it == r.results.measurements.end()) continue;
    const Measurement m = with_stats(it->second);
    ClogStudyRow w;
    if (!run_point(r.results, r.dir + "/results.json", w.engine, w.big_mass_fraction, w.d_over_dm)) continue;
    w.name = r.row.name, w.dir = table_relative(out_dir, r.dir);
    w.avalanches = val(m, "avalanches"), w.mean_size = val(m, "mean_size"), w.clogs = val(m, "clogs");
    const double n = w.avalanches, mean = w.mean_size, sd = val(m, "size_sd");
    // The measured phase's wall time adds up over resumes; wall_s is the last process's only.
    w.wall_s = std::max(r.results.timing.measured_wall_s, r.results.timing.wall_s);
    w.wall_per_avalanche_s = w.wall_s / std::max(1.0, w.clogs);
    w.sim_s = r.results.timing.measured_sim_s;
    // Why the run stopped: N avalanches, the target error on <s>, or the cap on simulated time.
    double target = 0;
    try {
      target = parse_scene(r.results.scene.resolved_toml, r.row.name).clog.target_rel_error;
    } catch (const InputError&) {
    }
    w.rel_error = val(m, "mean_size_rel_error");
    w.stopped_at = n >= val(m, "target_avalanches")                      ? "N"
                   : target > 0 && n >= 10 && w.rel_error <= target + 1e-12 ? "target"
                                                                            : "cap";
    w.reached_target = w.stopped_at != "cap";
    w.mean_size_ci_lower = val(m, "mean_size_ci_lower"), w.mean_size_ci_upper = val(m, "mean_size_ci_upper");
    w.mean_size_stderr = sd / std::sqrt(n);
    w.tail_scale = val(m, "tail_scale"), w.tail_scale_err = val(m, "tail_scale_err");
    w.clog_probability = val(m, "clog_probability_per_grain");
    w.clog_probability_lower = val(m, "clog_probability_per_grain_lower");
    w.clog_probability_upper = val(m, "clog_probability_per_grain_upper");
    w.flow_rate = r.results.outlet_flow().mean;
    w.avalanche_sizes = m.extra.value("avalanche_sizes", std::vector<std::int64_t>{});
    md += fmt::format("| {} | {:g} | {:g} | {:g} | {} | {} | {} | {} | {} | {:.0f} | {:.1f} | {} |\n", w.name,
                      w.d_over_dm, n, w.clogs, std::isfinite(mean) ? fmt::format("{:.1f}", mean) : "-",
                      std::isfinite(mean) ? fmt::format("[{:.1f}{}, {:.1f}]", w.mean_size_ci_lower,
                                                        val(m, "mean_size_ci_clamped") > 0 ? " (cut at 1 grain)" : "",
                                                        w.mean_size_ci_upper)
                                          : "-",
                      std::isfinite(mean) ? fmt::format("{:.0f} %", 100 * w.rel_error) : "-",
                      std::isfinite(w.tail_scale) ? fmt::format("{:.1f} +- {:.1f}", w.tail_scale, w.tail_scale_err)
                                                  : "-",
                      std::isfinite(mean) ? fmt::format("{:.3g}", w.clog_probability) : "-", w.flow_rate,
                      w.wall_per_avalanche_s, w.stopped_at);
    if (n >= 2 && mean > 0 && sd > 0) groups[{w.engine, w.big_mass_fraction}].push_back({w.d_over_dm, mean, sd / std::sqrt(n)});
    study.rows.push_back(std::move(w));
  }
  md += "\n";
  for (const auto& [key, pts] : groups) {
    ClogStudyFit ft;
    ft.engine = key.first, ft.big_mass_fraction = key.second, ft.points = pts.size();
    md += fmt::format("**{} X_B = {:g}**: ", key.first, key.second);
    try {
      const MeanSizeLawFits lf = fit_mean_size_laws(pts);
      const auto& p = lf.power_law;
      const auto& e = lf.exponential;
      ft.power_law = ClogPowerLawFit{p.a, p.a_err, p.r_c, p.r_c_err, p.gamma, p.gamma_err, p.chi2, p.p_value, p.ndf,
                                     p.r_c_at_bound};
      ft.exponential = ClogExponentialFit{e.b, e.b_err, e.a, e.a_err, e.chi2, e.p_value, e.ndf};
      ft.summary = lf.summary;
      md += lf.summary + "\n\n";  // both fits with their chi^2 and which fits better
    } catch (const std::invalid_argument& ex) {
      ft.error = ex.what();
      md += fmt::format("no fit ({})\n\n", ex.what());
    }
    study.fits.push_back(std::move(ft));
  }
  write_clog_study(out_dir + "/clogging_study.json", study);
  write_atomic_text(out_dir + "/clogging_study.md", std::string("# Clogging study\n\n").append(md));
  return md;
}

std::string run_clog_study(const ClogStudy& st, SweepOptions o) {
  const auto base = clog_study_base(st);
  o.base.insert(o.base.begin(), base.begin(), base.end());
  const auto rows = clog_study_rows(st, o.scene_path, o.base);
  return summarize_clog_study(run_sweep(o, rows), o.out_dir);
}

}  // namespace hopper
