#include "study/clog_tradeoff.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "compare/stats.hpp"
#include "core/material.hpp"
#include "core/scene_params.hpp"
#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "io/clog_study_io.hpp"
#include "io/results_json.hpp"
#include "run/run.hpp"

namespace hopper {
namespace fs = std::filesystem;

namespace {

// A --youngs token names a folder (dem_E<token>), so only number characters are allowed:
// that rules out paths ("1e9/..") and what strtod would also take (inf, nan, hex).
double parse_youngs(const std::string& t) {
  if (t.empty() || t.find_first_not_of("0123456789.eE+-") != std::string::npos)
    throw InputError(fmt::format("--youngs '{}': not a number (digits, '.', 'e' and a sign only: it names the "
                                 "folder dem_E<value>)",
                                 t));
  const char* b = t.data() + (t[0] == '+' ? 1 : 0);
  double v = 0;
  const auto [end, ec] = std::from_chars(b, t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size()) throw InputError(fmt::format("--youngs '{}': not a number", t));
  if (!(v > 0)) throw InputError(fmt::format("--youngs {}: E must be positive", t));
  const ParamSpec& e = *find_param("material", "youngs_modulus_pa");
  if (v < e.lo || v > e.hi)
    throw InputError(fmt::format("--youngs {}: E = {:g} Pa is outside material.youngs_modulus_pa's range [{:g}, {:g}] Pa",
                                 t, v, e.lo, e.hi));
  return v;
}

// One engine per setting; everything else is the study's.
ClogStudy setting_study(const ClogStudy& st, const ClogTradeSetting& c) {
  ClogStudy s = st;
  s.engines = {c.engine};
  return s;
}

// What `hopper clog-study --set <user's> --set <setting's> --out OUT/<setting>` gets.
SweepOptions setting_options(const ClogTradeSetting& c, const SweepOptions& o) {
  SweepOptions so = o;
  so.base.insert(so.base.end(), c.overrides.begin(), c.overrides.end());
  so.out_dir = o.out_dir + "/" + c.name;
  return so;
}

// The setting's base as run_clog_study makes it (the study's keys first), and its rows:
// mixtures outer, ratios inner (clog_study_rows' order).
std::vector<std::string> full_base(const ClogStudy& st, const SweepOptions& so) {
  auto b = clog_study_base(st);
  b.insert(b.end(), so.base.begin(), so.base.end());
  return b;
}

std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string last;
  for (std::string l; std::getline(in, l);)
    if (l.find_first_not_of(" \t\r") != std::string::npos) last = l;
  return last.substr(0, 160);
}

// Why a run has no row in its setting's clogging_study.json, from its folder alone (so a
// rerun and --recompute say the same).
std::string missing_reason(const std::string& dir) {
  if (!fs::exists(dir)) return "not run";
  if (fs::exists(dir + "/results.json")) return "results.json not summarized (no clogging measurement, or rerun)";
  if (fs::exists(dir + "/checkpoint.bin")) return "interrupted (checkpoint.bin: rerun to resume)";
  const std::string l = last_line(dir + "/log.txt");
  return l.empty() ? "no results.json" : "run failed: " + l;
}

// Particle-steps need every step the run took: timing.steps counts the last process's only
// (a resumed run's measure phase adds up in particle_steps_per_s x measured_wall_s).
std::uint64_t run_steps(const Results& r) {
  const double measured = r.grains > 0 ? r.timing.particle_steps_per_s * r.timing.measured_wall_s / double(r.grains) : 0;
  return std::max<std::uint64_t>(r.timing.steps, std::uint64_t(std::llround(measured)));
}

// Free text in a table cell or a quoted CSV field: one line, no separators.
std::string cell(std::string t) {
  for (char& ch : t)
    if (ch == '|' || ch == '"' || ch == '\n' || ch == '\r') ch = ch == '"' ? '\'' : ' ';
  return t;
}

std::string num(double v, const char* f = "{:.3g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(f), v) : "-";
}

}  // namespace

std::vector<ClogTradeSetting> clog_trade_ladder(const std::string& scene_path, const std::vector<std::string>& base,
                                                const std::vector<std::string>& youngs, bool box2d) {
  const Scene s = read_scene(scene_path, base);
  const double e0 = s.material.youngs_modulus_pa, ew0 = s.material.wall_youngs_modulus_pa, dt0 = s.time.dt_s;
  const double limit0 = stability(s).dt_limit_s;
  std::vector<std::string> tokens = youngs;
  if (tokens.empty())
    for (double f : {1.0, 3.33, 10.0, 33.3}) tokens.push_back(fmt::format("{:.6g}", e0 / f));
  std::vector<ClogTradeSetting> l;
  std::set<std::string> seen;
  for (const auto& t : tokens) {
    ClogTradeSetting c;
    c.token = t, c.name = "dem_E" + t, c.youngs_pa = parse_youngs(t);
    const std::string e = fmt::format("{:.6g}", c.youngs_pa);
    if (!seen.insert(e).second) throw InputError(fmt::format("--youngs {}: E = {} Pa is given twice", t, e));
    // The scene's dt as the same fraction of the stability limit at E (material.hpp). Not
    // the same dt / t_R (t_R ~ 1/sqrt(E)): the Hertz contact time grows only as E^(-2/5),
    // so at a fixed dt / t_R the steps per contact fall as E^(1/10) below
    // time.min_steps_per_contact (E / 3.33 already, on the clogging scene). The walls soften
    // with the grains so no contact gets stiffer.
    const double ew = ew0 * c.youngs_pa / e0;
    Scene exact = s;
    exact.material.youngs_modulus_pa = c.youngs_pa, exact.material.wall_youngs_modulus_pa = ew;
    c.dt_s = dt0 / limit0 * stability(exact).dt_limit_s;
    c.overrides = {"material.youngs_modulus_pa=" + e, fmt::format("material.wall_youngs_modulus_pa={:.6g}", ew),
                   fmt::format("time.dt_s={:.6g}", c.dt_s)};
    exact.time.dt_s = c.dt_s;
    c.dt_fraction_rayleigh = stability(exact).dt_fraction_rayleigh;
    l.push_back(c);
  }
  if (box2d) {
    ClogTradeSetting c;
    c.name = "box2d", c.engine = "box2d", c.dt_s = s.box2d.dt_s;
    l.push_back(c);
  }
  return l;
}

void check_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const ClogStudy& st, const SweepOptions& o) {
  // Checked here, or the scene reader's refusal below would be blamed on the first setting.
  const ParamSpec& xb = *find_param("grains", "big_mass_fraction");
  for (double x : st.mixtures)
    if (!(x >= xb.lo && x <= xb.hi))
      throw InputError(fmt::format("--mixtures {:g}: X_B (grains.big_mass_fraction) is outside [{:g}, {:g}]", x, xb.lo,
                                   xb.hi));
  for (const auto& c : ladder) {
    try {
      const ClogStudy s = setting_study(st, c);
      SweepOptions so = setting_options(c, o);
      so.base = full_base(s, so);
      if (c.engine == "dem") require_stable(read_scene(so.scene_path, so.base));
      plan_sweep(so, clog_study_rows(s, so.scene_path, so.base));  // reads every row's scene, creates nothing
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {}", c.engine == "dem" ? "--youngs " + c.token : "--box2d", e.what()));
    }
  }
}

ClogTradePoint clog_trade_point(const ClogTradeSetting& s, const ClogStudyRow& row, std::uint64_t grains,
                                std::uint64_t steps) {
  ClogTradePoint p;
  p.setting = s.name, p.engine = s.engine, p.youngs_pa = s.youngs_pa, p.dt_s = s.dt_s;
  p.dt_fraction_rayleigh = s.dt_fraction_rayleigh;
  p.big_mass_fraction = row.big_mass_fraction, p.d_over_dm = row.d_over_dm;
  p.ok = true;
  p.sizes = row.avalanche_sizes, p.avalanches = row.avalanches;
  p.mean_size = row.mean_size, p.ci_lower = row.mean_size_ci_lower, p.ci_upper = row.mean_size_ci_upper;
  p.stderr_ = row.mean_size_stderr, p.rel_half_width = row.rel_error;
  p.clog_probability = row.clog_probability, p.flow_rate = row.flow_rate;
  // Per completed avalanche (the sample a study pays for), not per clog as clog-study's
  // table: the first clog ends the opening flow, which is not an avalanche.
  p.wall_per_avalanche_s = p.avalanches > 0 ? row.wall_s / p.avalanches : NAN;
  p.wall_per_sim_s = row.sim_s > 0 ? row.wall_s / row.sim_s : NAN;
  // Grains x steps: what an avalanche costs whatever else loads the machine.
  p.particle_steps_per_avalanche = p.avalanches > 0 && grains > 0 ? double(grains) * double(steps) / p.avalanches : NAN;
  return p;
}

void compare_clog_points(std::vector<ClogTradePoint>& points) {
  std::map<std::pair<double, double>, std::size_t> ref;  // (X_B, D/d) -> the first point there
  for (std::size_t k = 0; k < points.size(); ++k) {
    ClogTradePoint& p = points[k];
    const std::size_t r = ref.try_emplace({p.big_mass_fraction, p.d_over_dm}, k).first->second;
    p.ratio = p.ratio_err = p.welch_z = p.welch_p = p.ks_p = NAN;
    if (!p.ok) {
      p.verdict = "failed";
      continue;
    }
    if (r == k) {
      p.verdict = "reference";
      continue;
    }
    const ClogTradePoint& q = points[r];
    if (!q.ok) {
      p.verdict = "no reference (failed)";
      continue;
    }
    p.ratio = p.mean_size / q.mean_size;
    p.ratio_err = std::abs(p.ratio) * std::hypot(p.stderr_ / p.mean_size, q.stderr_ / q.mean_size);
    try {
      const WelchTest w = welch_test(p.mean_size, p.stderr_, p.avalanches - 1, q.mean_size, q.stderr_, q.avalanches - 1);
      p.welch_z = w.z, p.welch_p = w.p_value;
    } catch (const std::invalid_argument&) {  // no spread on either side: no test
    }
    try {
      const std::vector<double> a(p.sizes.begin(), p.sizes.end()), b(q.sizes.begin(), q.sizes.end());
      p.ks_p = ks_two_sample(a, b).p_value;
    } catch (const std::invalid_argument&) {
    }
    // Fewer than 10 avalanches: neither test can tell a setting apart (clog.target_rel_error's floor too).
    p.verdict = p.avalanches < 10 || q.avalanches < 10 ? "too few avalanches"
                : p.welch_p >= 0.05 && p.ks_p >= 0.05  ? "within error"
                                                       : "differs";
  }
}

std::string cheapest_within_error(const std::vector<ClogTradePoint>& points) {
  const std::string head = "cheapest DEM setting within error at every ratio: ";
  if (points.empty()) return head + "none (no setting)";
  const std::string ref = points.front().setting;
  // Per setting, in order: within error everywhere, and the summed costs over its points.
  struct Cost {
    bool within = true;
    double steps = 0, wall = 0;
    double youngs = 0, dt = 0;
    bool dem = true;
  };
  std::vector<std::string> order;
  std::map<std::string, Cost> cost;
  for (const auto& p : points) {
    if (!cost.count(p.setting)) order.push_back(p.setting);
    Cost& c = cost[p.setting];
    c.within = c.within && (p.setting == ref ? p.ok : p.verdict == "within error");
    c.steps += p.particle_steps_per_avalanche, c.wall += p.wall_per_avalanche_s;
    c.youngs = p.youngs_pa, c.dt = p.dt_s, c.dem = p.engine == "dem";
  }
  const Cost& r = cost[ref];
  const std::string* best = nullptr;
  for (const auto& name : order) {
    const Cost& c = cost[name];
    if (name == ref || !c.dem || !c.within || !std::isfinite(c.steps)) continue;
    if (!best || c.steps < cost[*best].steps) best = &name;
  }
  if (!best) return head + fmt::format("none (reference {})", ref);
  const Cost& c = cost[*best];
  return head + fmt::format("{} (E = {:.3g} Pa, dt = {:.3g} s): {:.3g} x the particle-steps per avalanche of the "
                            "reference {}, {:.3g} x its wall s per avalanche",
                            *best, c.youngs, c.dt, c.steps / r.steps, ref, c.wall / r.wall);
}

std::vector<ClogTradePoint> summarize_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const ClogStudy& st,
                                                    const SweepOptions& o) {
  std::vector<ClogTradePoint> points;
  const std::size_t nr = st.ratios.size();
  for (const auto& c : ladder) {
    const ClogStudy s = setting_study(st, c);
    const SweepOptions so = setting_options(c, o);
    const auto rows = clog_study_rows(s, so.scene_path, full_base(s, so));
    ClogStudyFile file;
    std::string unreadable;
    if (fs::exists(so.out_dir + "/clogging_study.json")) try {
        file = read_clog_study(so.out_dir);
      } catch (const InputError& e) {
        unreadable = e.what();
      }
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto row = std::find_if(file.rows.begin(), file.rows.end(),
                                    [&](const ClogStudyRow& w) { return w.name == rows[k].name; });
      ClogTradePoint p;
      if (row != file.rows.end()) {
        std::uint64_t grains = 0, steps = 0;
        try {
          const Results res = read_results(row->dir + "/results.json");
          grains = res.grains, steps = run_steps(res);
        } catch (const InputError&) {  // the cost per avalanche shows "-"
        }
        p = clog_trade_point(c, *row, grains, steps);
      } else {
        p.setting = c.name, p.engine = c.engine, p.youngs_pa = c.youngs_pa, p.dt_s = c.dt_s;
        p.dt_fraction_rayleigh = c.dt_fraction_rayleigh;
        p.error = unreadable.empty() ? missing_reason(so.out_dir + "/" + rows[k].name) : unreadable;
      }
      // Matched to the reference by the point asked for (the run's own D/d has 6 digits).
      p.big_mass_fraction = st.mixtures[k / nr], p.d_over_dm = st.ratios[k % nr];
      p.run = c.name + "/" + rows[k].name;
      points.push_back(std::move(p));
    }
  }
  compare_clog_points(points);
  return points;
}

bool has_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const std::string& out_dir) {
  for (const auto& c : ladder)
    if (fs::exists(out_dir + "/" + c.name + "/clogging_study.json")) return true;
  return false;
}

std::vector<ClogTradePoint> run_clog_tradeoff(const std::vector<ClogTradeSetting>& ladder, const ClogStudy& st,
                                              const SweepOptions& o, const ClogStudyRunner& run_one) {
  const ClogStudyRunner run =
      run_one ? run_one : [](const ClogStudy& s, const SweepOptions& so) { run_clog_study(s, so); };
  // One setting at a time, each with o.jobs processes: the costs are measured under one load.
  for (const auto& c : ladder) {
    if (o.stop && *o.stop) throw Interrupted("clog-tradeoff interrupted: run it again to resume");
    if (o.progress) fmt::print(stderr, "clog-tradeoff: {} into {}/{}\n", c.name, o.out_dir, c.name);
    run(setting_study(st, c), setting_options(c, o));
  }
  return summarize_clog_tradeoff(ladder, st, o);
}

std::string clog_tradeoff_markdown(const std::vector<ClogTradePoint>& points) {
  std::string md =
      "| setting | engine | E (Pa) | dt (s) | dt/t_R | X_B | D/d | avalanches | <s> | 95 % CI | rel. half-width | "
      "p_clog/grain | flow (m_S/s) | wall s / avalanche | wall s / sim s | particle-steps / avalanche | "
      "<s>/<s>_ref | Welch z | Welch p | KS p | verdict |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : points) {
    const bool dem = p.engine == "dem";
    md += fmt::format("| {} | {} | {} | {:.3g} | {} | {:g} | {:g} | ", p.setting, p.engine,
                      dem ? fmt::format("{:.3g}", p.youngs_pa) : "-", p.dt_s,
                      dem ? fmt::format("{:.3g}", p.dt_fraction_rayleigh) : "-", p.big_mass_fraction, p.d_over_dm);
    if (!p.ok) {
      md += fmt::format("failed: {} | | | | | | | | | | | | | {} |\n", cell(p.error), p.verdict);
      continue;
    }
    md += fmt::format(
        "{:g} | {} | [{}, {}] | {} | {} | {} | {} | {} | {}{} | {} | {} | {} | {} | {} |\n", p.avalanches,
        num(p.mean_size, "{:.1f}"), num(p.ci_lower, "{:.1f}"), num(p.ci_upper, "{:.1f}"),
        std::isfinite(p.rel_half_width) ? fmt::format("{:.0f} %", 100 * p.rel_half_width) : "-",
        num(p.clog_probability), num(p.flow_rate, "{:.0f}"), num(p.wall_per_avalanche_s, "{:.2f}"),
        num(p.wall_per_sim_s, "{:.1f}"), num(p.particle_steps_per_avalanche),
        dem ? "" : " (Box2D steps at its dt)",
        std::isfinite(p.ratio) ? fmt::format("{:.3f} +- {:.3f}", p.ratio, p.ratio_err) : "-", num(p.welch_z, "{:.2f}"),
        num(p.welch_p), num(p.ks_p), p.verdict);
  }
  return md + "\n" + cheapest_within_error(points) + "\n";
}

void write_clog_tradeoff(const std::string& out_dir, const std::vector<ClogTradePoint>& points) {
  nlohmann::json rows = nlohmann::json::array();
  std::string csv =
      "setting,engine,youngs_pa,dt_s,dt_fraction_rayleigh,big_mass_fraction,d_over_dm,ok,error,avalanches,mean_size,"
      "ci_lower,ci_upper,rel_half_width,clog_probability_per_grain,flow_rate,wall_per_avalanche_s,wall_per_sim_s,"
      "particle_steps_per_avalanche,ratio,ratio_err,welch_z,welch_p,ks_p,verdict,run\n";
  for (const auto& p : points) {
    rows.push_back({{"setting", p.setting}, {"engine", p.engine}, {"youngs_pa", p.youngs_pa}, {"dt_s", p.dt_s},
                    {"dt_fraction_rayleigh", p.dt_fraction_rayleigh}, {"big_mass_fraction", p.big_mass_fraction},
                    {"d_over_dm", p.d_over_dm}, {"ok", p.ok}, {"error", p.error}, {"run", p.run},
                    {"avalanches", p.avalanches}, {"mean_size", p.mean_size}, {"mean_size_ci_lower", p.ci_lower},
                    {"mean_size_ci_upper", p.ci_upper}, {"mean_size_stderr", p.stderr_},
                    {"rel_half_width", p.rel_half_width}, {"clog_probability_per_grain", p.clog_probability},
                    {"flow_rate", p.flow_rate}, {"wall_per_avalanche_s", p.wall_per_avalanche_s},
                    {"wall_per_sim_s", p.wall_per_sim_s}, {"particle_steps_per_avalanche", p.particle_steps_per_avalanche},
                    {"ratio_to_reference", p.ratio}, {"ratio_err", p.ratio_err}, {"welch_z", p.welch_z},
                    {"welch_p", p.welch_p}, {"ks_p", p.ks_p}, {"verdict", p.verdict}});
    csv += fmt::format(
        "\"{}\",{},{:.6g},{:.6g},{:.6g},{:g},{:g},{},\"{}\",{:g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},"
        "{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},\"{}\",\"{}\"\n",
        p.setting, p.engine, p.youngs_pa, p.dt_s, p.dt_fraction_rayleigh, p.big_mass_fraction, p.d_over_dm, p.ok,
        cell(p.error), p.avalanches, p.mean_size, p.ci_lower, p.ci_upper, p.rel_half_width, p.clog_probability, p.flow_rate,
        p.wall_per_avalanche_s, p.wall_per_sim_s, p.particle_steps_per_avalanche, p.ratio, p.ratio_err, p.welch_z,
        p.welch_p, p.ks_p, p.verdict, p.run);
  }
  const nlohmann::json j = {{"rows", rows}, {"cheapest", cheapest_within_error(points)}};
  write_atomic_text(out_dir + "/clog_tradeoff.json", j.dump(1) + "\n");
  write_atomic_text(out_dir + "/clog_tradeoff.csv", csv);
  write_atomic_text(out_dir + "/clog_tradeoff.md", "# Clogging trade study\n\n" + clog_tradeoff_markdown(points));
}

}  // namespace hopper
