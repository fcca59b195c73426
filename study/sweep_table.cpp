#include "study/sweep_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "io/results_json.hpp"
#include "measure/beverloo_fit.hpp"

namespace hopper {
namespace {

using nlohmann::json;
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct Row {
  const SweepRun* run;
  Scene scene;
  double q = NAN, q_err = NAN, kq = NAN, kq_err = NAN, phi_key = NAN, vn_key = NAN, hc = NAN, hc_err = NAN;
  bool steady = false, clogged = false;
};

}  // namespace

std::string merge_sweep(const SweepFile& f, const std::string& out_dir, const std::vector<SweepRun>& runs) {
  std::vector<Row> rows;
  for (const SweepRun& r : runs) {
    auto ov = f.base;
    ov.insert(ov.end(), r.row.overrides.begin(), r.row.overrides.end());
    Row w{&r, read_scene(f.scene_path, ov)};
    if (r.ok) {
      const Results& res = r.results;
      const Estimate& q = res.outlet_flow();
      w.q = q.mean, w.q_err = q.stderr_, w.steady = q.steady, w.clogged = res.value("outlet_flow", "clogged") > 0 ||
                                                                 res.value("clogging", "clogged_at_end") > 0;
      const Estimate& kq = res.estimate("key_area", "flow_rate");
      w.kq = kq.mean, w.kq_err = kq.stderr_;
      w.phi_key = res.estimate("key_area", "packing_fraction").mean;
      w.vn_key = res.estimate("key_area", "normal_velocity").mean;
      w.hc = res.value("columns", "critical_height_mm"), w.hc_err = res.value("columns", "critical_height_err_mm");
    }
    rows.push_back(std::move(w));
  }
  json table = json::array();
  std::string csv =
      "name,engine,ok,outlet_mm,big_mass_fraction,size_ratio,seed,flow_mS_per_s,flow_err,steady,clogged,"
      "key_area_flow_mS_per_s,key_area_flow_err,key_area_packing,key_area_vn_m_s,critical_height_mm,"
      "critical_height_err_mm,bulk_packing,wall_s,dir\n";
  std::string md = "| run | engine | D (mm) | X_B | gamma | Q (m_S/s) | steady | key-area Q | phi_key | H_c (mm) |\n"
                   "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const Row& w : rows) {
    const SweepRun& r = *w.run;
    const Scene& s = w.scene;
    const double bulk = r.ok ? r.results.bulk_packing() : NAN;
    table.push_back({{"name", r.row.name},      {"engine", r.row.engine},      {"dir", r.dir},
                     {"results", r.dir + "/results.json"},                       {"ok", r.ok},
                     {"error", r.error},         {"overrides", r.row.overrides},
                     {"outlet_mm", s.hopper.outlet_m * 1e3}, {"big_mass_fraction", s.grains.big_mass_fraction},
                     {"size_ratio", s.grains.size_ratio},    {"seed", s.seed},
                     {"flow_mS_per_s", num(w.q)}, {"flow_err", num(w.q_err)}, {"steady", w.steady},
                     {"clogged", w.clogged},     {"key_area_flow_mS_per_s", num(w.kq)},
                     {"key_area_flow_err", num(w.kq_err)}, {"key_area_packing", num(w.phi_key)},
                     {"key_area_vn_m_s", num(w.vn_key)}, {"critical_height_mm", num(w.hc)},
                     {"critical_height_err_mm", num(w.hc_err)}, {"bulk_packing", num(bulk)},
                     {"wall_s", r.ok ? r.results.timing.wall_s : NAN}});
    csv += fmt::format("{},{},{},{:g},{:g},{:g},{},{:.6g},{:.6g},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},"
                       "{:.6g},{}\n",
                       r.row.name, r.row.engine, r.ok, s.hopper.outlet_m * 1e3, s.grains.big_mass_fraction,
                       s.grains.size_ratio, s.seed, w.q, w.q_err, w.steady, w.clogged, w.kq, w.kq_err, w.phi_key,
                       w.vn_key, w.hc, w.hc_err, bulk, r.ok ? r.results.timing.wall_s : NAN, r.dir);
    md += r.ok ? fmt::format("| {} | {} | {:g} | {:g} | {:g} | {:.1f} +- {:.1f} | {} | {:.1f} +- {:.1f} | {:.3f} | {:.1f} |\n",
                             r.row.name, r.row.engine, s.hopper.outlet_m * 1e3, s.grains.big_mass_fraction,
                             s.grains.size_ratio, w.q, w.q_err, w.clogged ? "CLOGGED" : w.steady ? "yes" : "no", w.kq,
                             w.kq_err, w.phi_key, w.hc)
               : fmt::format("| {} | {} | {:g} | {:g} | {:g} | not done: {} | | | | |\n", r.row.name, r.row.engine,
                             s.hopper.outlet_m * 1e3, s.grains.big_mass_fraction, s.grains.size_ratio,
                             r.error.empty() ? "no results" : r.error.substr(0, 80));
  }
  write_atomic_text(out_dir + "/table.json", table.dump(1) + "\n");
  write_atomic_text(out_dir + "/table.csv", csv);

  // Beverloo: groups of runs that differ only in D (and the seed: seeds are pooled), i.e.
  // the same engine and the same scene once the outlet, the seed and the run windows are
  // set aside. Anything else that differs (W, fill, dt, material, the measurements made)
  // makes another group: runs of two widths are two curves, not one.
  std::map<std::tuple<std::string, double, double, std::string>, std::vector<const Row*>> groups;
  for (const Row& w : rows) {
    Scene rest = w.scene;
    rest.hopper.outlet_m = 0, rest.seed = 0, rest.run = Scene{}.run, rest.output = Scene{}.output;
    groups[{w.run->row.engine, w.scene.grains.big_mass_fraction, w.scene.grains.size_ratio, canonical_toml(rest)}]
        .push_back(&w);
  }
  json fits = json::array();
  std::string bmd = "\n| engine | X_B | gamma | d (mm) | C | k | chi2/ndf | n (free exponent) | excluded |\n"
                    "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [key, members] : groups) {
    std::vector<BeverlooPoint> pts;
    std::map<double, int> outlets;
    for (const Row* w : members) {
      BeverlooPoint p{w->scene.hopper.outlet_m, w->q, w->q_err};
      if (!w->run->ok) p.included = false, p.reason = "not done";
      else if (w->clogged) p.included = false, p.reason = "clogged";
      else if (!w->steady) p.included = false, p.reason = "not steady";
      else if (!(w->q > 0 && w->q_err > 0)) p.included = false, p.reason = "no error bar";
      if (p.included) outlets[p.outlet_m]++;
      pts.push_back(p);
    }
    if (outlets.size() < 3) continue;
    const Scene& s = members.front()->scene;
    const double d = mass_mean_diameter(s.grains.big_mass_fraction, s.grains.small_diameter_m, s.big_diameter());
    try {
      const BeverlooFit b = fit_beverloo(pts, s.gravity.effective(), d);
      json ex = json::array();
      std::string exs;
      for (const auto& p : b.excluded) ex.push_back({{"outlet_mm", p.outlet_m * 1e3}, {"reason", p.reason}}),
                                       exs += fmt::format("{:g} mm ({}) ", p.outlet_m * 1e3, p.reason);
      json fe = nullptr;
      if (b.free_exponent) fe = {{"n", b.free_exponent->n}, {"n_err", b.free_exponent->n_err},
                                 {"k", b.free_exponent->k}, {"k_err", b.free_exponent->k_err},
                                 {"converged", b.free_exponent->converged}};
      fits.push_back({{"engine", std::get<0>(key)}, {"x_b", std::get<1>(key)}, {"size_ratio", std::get<2>(key)},
                      {"d_mm", d * 1e3}, {"c", b.c}, {"c_err", b.c_err}, {"k", b.k}, {"k_err", b.k_err},
                      {"cov_c_k", b.cov_c_k}, {"chi2", b.chi2}, {"ndf", b.ndf}, {"p_value", b.p_value},
                      {"points", b.points_used}, {"q_unit", "m_S/s"},
                      {"c_unit", "m_S/s / (sqrt(m/s^2) m^1.5)"}, {"excluded", ex}, {"free_exponent", fe}});
      bmd += fmt::format("| {} | {:g} | {:g} | {:.3f} | {:.4g} +- {:.2g} | {:.3f} +- {:.3f} | {:.2f}/{} | {} | {} |\n",
                         std::get<0>(key), std::get<1>(key), std::get<2>(key), d * 1e3, b.c, b.c_err, b.k, b.k_err,
                         b.chi2, b.ndf,
                         b.free_exponent ? fmt::format("{:.2f} +- {:.2f}", b.free_exponent->n, b.free_exponent->n_err)
                                         : std::string("-"),
                         exs);
    } catch (const std::invalid_argument& e) {
      bmd += fmt::format("| {} | {:g} | {:g} | | fit failed: {} | | | | |\n", std::get<0>(key), std::get<1>(key),
                         std::get<2>(key), e.what());
    }
  }
  if (!fits.empty()) {
    write_atomic_text(out_dir + "/beverloo.json", json({{"fits", fits}}).dump(1) + "\n");
    md += bmd;
  }
  write_atomic_text(out_dir + "/table.md", md);
  return md;
}

}  // namespace hopper
