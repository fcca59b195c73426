#include "results_json.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "atomic_file.hpp"
#include "core/input_error.hpp"
#include "io/json_file.hpp"

namespace hopper {
namespace {

using nlohmann::json;

// NaN is not JSON: written as null, read back as NaN (io/json_file.hpp).
json num(double v) { return json_number(v); }
double get_num(const json& j) { return number_or_nan(j); }
json nums(const std::vector<double>& v) { return json_numbers(v); }
std::vector<double> get_nums(const json& j) { return numbers_or_nan(j); }

json to_json(const Measurement& m) {
  json j = json::object();
  if (!m.estimates.empty()) {
    json e = json::object();
    for (const auto& [k, v] : m.estimates) e[k] = to_json(v);
    j["estimates"] = e;
  }
  if (!m.values.empty()) {
    json e = json::object();
    for (const auto& [k, v] : m.values) e[k] = num(v);
    j["values"] = e;
  }
  if (!m.profiles.empty()) {
    json e = json::object();
    for (const auto& [k, p] : m.profiles)
      e[k] = {{"x_name", p.x_name}, {"x_unit", p.x_unit}, {"unit", p.unit},
              {"x", nums(p.x)},     {"mean", nums(p.mean)}, {"stderr", nums(p.stderr_)}};
    j["profiles"] = e;
  }
  if (!m.series.empty()) {
    json e = json::object();
    for (const auto& [k, s] : m.series) e[k] = {{"unit", s.unit}, {"values", nums(s.values)}};
    j["series"] = e;
  }
  if (!m.extra.empty()) j["extra"] = m.extra;
  return j;
}

Measurement measurement_from_json(const json& j) {
  Measurement m;
  if (j.contains("estimates"))
    for (const auto& [k, v] : j["estimates"].items()) m.estimates[k] = estimate_from_json(v);
  if (j.contains("values"))
    for (const auto& [k, v] : j["values"].items()) m.values[k] = get_num(v);
  if (j.contains("profiles"))
    for (const auto& [k, v] : j["profiles"].items())
      m.profiles[k] = {v.at("x_name"), v.at("x_unit"), v.at("unit"), get_nums(v.at("x")), get_nums(v.at("mean")),
                       get_nums(v.at("stderr"))};
  if (j.contains("series"))
    for (const auto& [k, v] : j["series"].items()) m.series[k] = {v.at("unit"), get_nums(v.at("values"))};
  if (j.contains("extra")) m.extra = j["extra"];
  return m;
}

json to_json(const ReductionInfo& r) {
  return {{"of", r.of},
          {"changes", r.changes},
          {"quantity", r.quantity},
          {"bias_pct", {num(r.bias_lo_pct), num(r.bias_hi_pct)}},
          {"measured", r.measured},
          {"source", r.source},
          {"overridden", r.overridden}};
}

ReductionInfo reduction_from_json(const json& j) {
  ReductionInfo r;
  r.of = j.at("of"), r.quantity = j.at("quantity"), r.source = j.at("source");
  r.changes = j.at("changes").get<std::vector<std::string>>();
  const auto& b = j.at("bias_pct");
  r.bias_lo_pct = get_num(b.at(0)), r.bias_hi_pct = get_num(b.at(1));
  r.measured = j.value("measured", "");
  r.overridden = j.value("overridden", std::vector<std::string>{});
  return r;
}

json to_json(const FillInfo& f) {
  return {{"grains_small", f.n_small},           {"grains_big", f.n_big},
          {"mass_fraction_big", f.mass_fraction_big}, {"pour_time_s", f.pour_time_s},
          {"settle_time_s", f.settle_time_s},    {"settled", f.settled},
          {"ke_per_grain_mS_gstar_dS", num(f.ke_per_grain)}, {"pile_top_mm", num(f.pile_top_m * 1e3)},
          {"pile_from", f.pile_from}};
}

FillInfo fill_from_json(const json& j) {
  FillInfo f;
  f.n_small = j.at("grains_small"), f.n_big = j.at("grains_big");
  f.mass_fraction_big = get_num(j.at("mass_fraction_big"));
  f.pour_time_s = get_num(j.at("pour_time_s")), f.settle_time_s = get_num(j.at("settle_time_s"));
  f.settled = j.at("settled");
  f.ke_per_grain = get_num(j.at("ke_per_grain_mS_gstar_dS"));
  f.pile_top_m = get_num(j.at("pile_top_mm")) * 1e-3;
  f.pile_from = j.value("pile_from", "");
  return f;
}

// Version 1 (before observers): summary.outlet_flow_rate, fill.bulk_packing_fraction,
// series.outlet_flow_rate_mS_per_s and series.kinetic_energy_J.
void read_v1_measurements(const json& j, Results& r) {
  const auto& series = j.at("series");
  if (series.contains("kinetic_energy_J"))
    r.measurements["kinetic_energy"].series["kinetic_energy"] = {"J", get_nums(series["kinetic_energy_J"])};
  const auto& summary = j.at("summary");
  if (summary.contains("outlet_flow_rate")) {
    auto& m = r.measurements["outlet_flow"];
    m.estimates["flow_rate"] = estimate_from_json(summary["outlet_flow_rate"]);
    m.series["flow_rate"] = {"m_S/s", get_nums(series.at("outlet_flow_rate_mS_per_s"))};
  }
  if (j.contains("fill") && j["fill"].contains("bulk_packing_fraction")) {
    auto& m = r.measurements["bulk_packing"];
    m.values["packing_fraction"] = get_num(j["fill"]["bulk_packing_fraction"]);
    m.extra["region_mm"] = j["fill"].value("bulk_region_mm", json::array());
  }
}

}  // namespace

const Estimate& Results::estimate(const std::string& measurement, const std::string& key) const {
  static const Estimate none;
  const auto m = measurements.find(measurement);
  if (m == measurements.end()) return none;
  const auto e = m->second.estimates.find(key);
  return e == m->second.estimates.end() ? none : e->second;
}

double Results::value(const std::string& measurement, const std::string& key) const {
  const auto m = measurements.find(measurement);
  if (m == measurements.end()) return NAN;
  const auto v = m->second.values.find(key);
  return v == m->second.values.end() ? NAN : v->second;
}

json to_json(const Estimate& e) {
  return {{"mean", num(e.mean)},           {"stderr", num(e.stderr_)},           {"unit", e.unit},
          {"blocks", e.blocks},            {"first_half", num(e.first_half)},    {"second_half", num(e.second_half)},
          {"steady", e.steady}};
}

Estimate estimate_from_json(const json& j) {
  Estimate e;
  e.mean = get_num(j.at("mean")), e.stderr_ = get_num(j.at("stderr"));
  e.unit = j.value("unit", "");
  e.blocks = j.value("blocks", 0);
  e.first_half = j.contains("first_half") ? get_num(j["first_half"]) : NAN;
  e.second_half = j.contains("second_half") ? get_num(j["second_half"]) : NAN;
  e.steady = j.value("steady", false);
  return e;
}

json to_json(const Results& r) {
  json j;
  j["schema"] = "hopper-results";
  j["schema_version"] = r.schema_version;
  j["engine"] = r.engine;
  j["version"] = r.version;
  j["git"] = r.git;
  if (!r.build.empty()) j["build"] = r.build;
  j["seed"] = r.seed;
  j["threads"] = r.threads;
  j["threads_used"] = r.threads_used;
  j["scene"] = {{"source", r.scene.source},
                {"kind", r.scene.kind},
                {"sha256", r.scene.sha256},
                {"fill_hash", r.scene.fill_hash},
                {"resolved_toml", r.scene.resolved_toml}};
  if (r.reduction) j["reduction"] = to_json(*r.reduction);
  json d = json::object();
  for (const auto& q : r.derived) d[q.name] = {{"value", num(q.value)}, {"unit", q.unit}};
  j["derived"] = d;
  j["grains"] = r.grains;
  if (r.hopper) j["fill"] = to_json(r.fill);
  j["t_s"] = nums(r.t_s);
  json m = json::object();
  for (const auto& [name, meas] : r.measurements) m[name] = to_json(meas);
  j["measurements"] = m;
  if (!r.final_grains.is_null()) j["final_grains"] = r.final_grains;
  j["timing"] = {{"steps", r.timing.steps},
                 {"wall_s", r.timing.wall_s},
                 {"measured_wall_s", r.timing.measured_wall_s},
                 {"measured_sim_s", r.timing.measured_sim_s},
                 {"particle_steps_per_s", r.timing.particle_steps_per_s},
                 {"recycled", r.timing.recycled}};
  j["snapshots"] = r.snapshots;
  return j;
}

Results results_from_json(const json& j, const std::string& where) {
  if (!j.is_object() || j.value("schema", "") != "hopper-results")
    throw InputError(fmt::format("{}: not a hopper results file (no \"schema\": \"hopper-results\")", where));
  const int version = j.value("schema_version", 0);
  if (version != 1 && version != 2)
    throw InputError(fmt::format("{}: schema_version {} is not one this build reads (1 or 2); this is hopper "
                                 "results version {}",
                                 where, version, kResultsSchemaVersion));
  Results r;
  try {
    r.schema_version = version;
    r.engine = j.at("engine"), r.version = j.at("version"), r.git = j.value("git", "");
    r.build = j.value("build", "");
    r.seed = j.at("seed"), r.threads = j.at("threads");
    r.threads_used = j.value("threads_used", r.threads);  // files before issue 22 did not record it
    const auto& sc = j.at("scene");
    r.scene = {sc.at("source"), sc.at("kind"), sc.at("sha256"), sc.value("fill_hash", ""), sc.at("resolved_toml")};
    if (j.contains("reduction")) r.reduction = reduction_from_json(j["reduction"]);
    for (const auto& [k, v] : j.at("derived").items()) r.derived.push_back({k, get_num(v.at("value")), v.at("unit")});
    r.hopper = r.scene.kind == "hopper";
    if (r.hopper && j.contains("fill")) r.fill = fill_from_json(j["fill"]);
    const auto& t = j.at("timing");
    r.timing.steps = t.at("steps"), r.timing.recycled = t.value("recycled", std::uint64_t(0));
    r.timing.wall_s = get_num(t.at("wall_s")), r.timing.measured_wall_s = get_num(t.at("measured_wall_s"));
    r.timing.particle_steps_per_s = get_num(t.at("particle_steps_per_s"));
    r.timing.measured_sim_s = t.contains("measured_sim_s") ? get_num(t["measured_sim_s"]) : NAN;
    r.snapshots = j.value("snapshots", std::vector<std::string>{});
    if (version == 1) {
      r.grains = j.at("summary").at("grains");
      r.t_s = get_nums(j.at("series").at("t_s"));
      read_v1_measurements(j, r);
      if (j["summary"].contains("final_grains")) r.final_grains = j["summary"]["final_grains"];
    } else {
      r.grains = j.at("grains");
      r.t_s = get_nums(j.at("t_s"));
      for (const auto& [name, m] : j.at("measurements").items()) r.measurements[name] = measurement_from_json(m);
      if (j.contains("final_grains")) r.final_grains = j["final_grains"];
    }
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: malformed hopper results (version {}): {}", where, version, e.what()));
  }
  return r;
}

Results read_results(const std::string& path) {
  std::string file = path;
  if (std::filesystem::is_directory(path)) file = (std::filesystem::path(path) / "results.json").string();
  return results_from_json(read_json_file(file, "the results file"), file);
}

void write_results(const std::string& path, const Results& r) { write_json_file(path, to_json(r)); }

}  // namespace hopper
