#include "io/clog_study_io.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "core/input_error.hpp"
#include "io/json_file.hpp"
#include "io/sweep_table_io.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double num_at(const json& r, const char* k) { return r.contains(k) ? number_or_nan(r[k]) : NAN; }
double pair_at(const json& r, const char* k, int i) {
  return r.contains(k) && r[k].is_array() && r[k].size() == 2 ? number_or_nan(r[k][i]) : NAN;
}

}  // namespace

void write_clog_study(const std::string& path, const ClogStudyFile& f) {
  json rows = json::array(), fits = json::array();
  for (const auto& r : f.rows)
    rows.push_back({{"name", r.name}, {"engine", r.engine}, {"dir", r.dir}, {"big_mass_fraction", r.big_mass_fraction},
                    {"d_over_dm", r.d_over_dm}, {"avalanches", r.avalanches}, {"clogs", r.clogs},
                    {"mean_size", json_number(r.mean_size)},
                    {"mean_size_ci", {json_number(r.mean_size_ci_lower), json_number(r.mean_size_ci_upper)}},
                    {"mean_size_stderr", json_number(r.mean_size_stderr)}, {"rel_error", json_number(r.rel_error)},
                    {"tail_scale", json_number(r.tail_scale)}, {"tail_scale_err", json_number(r.tail_scale_err)},
                    {"clog_probability_per_grain", json_number(r.clog_probability)},
                    {"clog_probability_ci", {json_number(r.clog_probability_lower), json_number(r.clog_probability_upper)}},
                    {"flow_rate_mS_per_s", json_number(r.flow_rate)}, {"wall_s", r.wall_s}, {"sim_s", r.sim_s},
                    {"wall_per_avalanche_s", r.wall_per_avalanche_s}, {"reached_target", r.reached_target},
                    {"stopped_at", r.stopped_at}, {"avalanche_sizes", r.avalanche_sizes}});
  for (const auto& ft : f.fits) {
    json fj = {{"engine", ft.engine}, {"big_mass_fraction", ft.big_mass_fraction}, {"points", ft.points}};
    if (const auto& p = ft.power_law)
      fj["power_law"] = {{"a", p->a}, {"a_err", p->a_err}, {"r_c", p->r_c}, {"r_c_err", p->r_c_err},
                         {"gamma", p->gamma}, {"gamma_err", p->gamma_err}, {"chi2", p->chi2}, {"ndf", p->ndf},
                         {"p_value", json_number(p->p_value)}, {"r_c_at_bound", p->r_c_at_bound}};
    if (const auto& e = ft.exponential)
      fj["exponential"] = {{"b", e->b}, {"b_err", e->b_err}, {"a", e->a}, {"a_err", e->a_err}, {"chi2", e->chi2},
                           {"ndf", e->ndf}, {"p_value", json_number(e->p_value)}};
    if (!ft.summary.empty()) fj["summary"] = ft.summary;
    if (!ft.error.empty()) fj["error"] = ft.error;
    fits.push_back(fj);
  }
  write_json_file(path, json{{"rows", rows}, {"fits", fits}});
}

ClogStudyFile read_clog_study(const std::string& path) {
  const fs::path file = fs::is_directory(path) ? fs::path(path) / "clogging_study.json" : fs::path(path);
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const json j = read_json_file(file.string(), "the clogging study");
  if (!j.is_object() || !j.contains("rows") || !j["rows"].is_array())
    throw InputError(fmt::format("{}: expected {{\"rows\": [...], \"fits\": [...]}} (io/clog_study_io.hpp)",
                                 file.string()));
  ClogStudyFile out;
  for (std::size_t i = 0; i < j["rows"].size(); ++i) {
    const json& r = j["rows"][i];
    ClogStudyRow w;
    try {
      w.name = r.at("name").get<std::string>(), w.engine = r.at("engine").get<std::string>();
      w.dir = resolve_run_dir(dir, r.value("dir", w.name)).string();
      w.big_mass_fraction = r.at("big_mass_fraction").get<double>(), w.d_over_dm = r.at("d_over_dm").get<double>();
      w.avalanches = num_at(r, "avalanches"), w.clogs = num_at(r, "clogs");
      w.mean_size = num_at(r, "mean_size"), w.mean_size_stderr = num_at(r, "mean_size_stderr");
      w.mean_size_ci_lower = pair_at(r, "mean_size_ci", 0), w.mean_size_ci_upper = pair_at(r, "mean_size_ci", 1);
      w.rel_error = num_at(r, "rel_error"), w.tail_scale = num_at(r, "tail_scale");
      w.tail_scale_err = num_at(r, "tail_scale_err"), w.clog_probability = num_at(r, "clog_probability_per_grain");
      w.clog_probability_lower = pair_at(r, "clog_probability_ci", 0);
      w.clog_probability_upper = pair_at(r, "clog_probability_ci", 1);
      w.flow_rate = num_at(r, "flow_rate_mS_per_s"), w.wall_s = num_at(r, "wall_s"), w.sim_s = num_at(r, "sim_s");
      w.wall_per_avalanche_s = num_at(r, "wall_per_avalanche_s");
      w.reached_target = r.value("reached_target", false), w.stopped_at = r.value("stopped_at", "");
      w.avalanche_sizes = r.value("avalanche_sizes", std::vector<std::int64_t>{});
    } catch (const json::exception& e) {
      throw InputError(fmt::format("{}: rows[{}]: {} (needs name, engine, big_mass_fraction, d_over_dm)",
                                   file.string(), i, e.what()));
    }
    out.rows.push_back(std::move(w));
  }
  for (std::size_t i = 0; j.contains("fits") && i < j["fits"].size(); ++i) {
    const json& f = j["fits"][i];
    ClogStudyFit ft;
    try {
      ft.engine = f.at("engine").get<std::string>(), ft.big_mass_fraction = f.at("big_mass_fraction").get<double>();
      ft.points = f.value("points", std::size_t(0));
      ft.summary = f.value("summary", ""), ft.error = f.value("error", "");
      if (f.contains("power_law")) {
        const json& p = f["power_law"];
        ft.power_law = ClogPowerLawFit{p.at("a"), p.at("a_err"), p.at("r_c"), p.at("r_c_err"), p.at("gamma"),
                                       p.at("gamma_err"), p.at("chi2"), num_at(p, "p_value"), p.at("ndf"),
                                       p.value("r_c_at_bound", false)};
      }
      if (f.contains("exponential")) {
        const json& e = f["exponential"];
        ft.exponential = ClogExponentialFit{e.at("b"), e.at("b_err"), e.at("a"), e.at("a_err"), e.at("chi2"),
                                            num_at(e, "p_value"), e.at("ndf")};
      }
    } catch (const json::exception& e) {
      throw InputError(fmt::format("{}: fits[{}]: {}", file.string(), i, e.what()));
    }
    out.fits.push_back(std::move(ft));
  }
  return out;
}

}  // namespace hopper
