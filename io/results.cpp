#include "results.hpp"

#include "atomic_file.hpp"
#include "core/scene_reader.hpp"
#include "protocol/derived.hpp"
#include "sha256.hpp"
#include "version.hpp"

namespace hopper {

nlohmann::json results_json(const Scene& s, const RunResult& r, int threads) {
  using nlohmann::json;
  json j;
  j["schema"] = "hopper-results";
  j["schema_version"] = kResultsSchemaVersion;
  j["engine"] = r.engine;
  j["version"] = kVersion;
  j["git"] = kGitDescribe;
  j["seed"] = s.seed;
  j["threads"] = threads;
  const std::string canon = canonical_toml(s);
  j["scene"] = {{"source", s.source},
                {"kind", s.kind == SceneKind::hopper ? "hopper" : "free"},
                {"sha256", sha256_hex(canon)},
                {"fill_hash", fill_hash(s, r.engine)},
                {"resolved_toml", canon}};
  json d = json::object();
  for (const auto& q : derived_quantities(s)) d[q.name] = {{"value", q.value}, {"unit", q.unit}};
  j["derived"] = d;
  if (s.kind == SceneKind::hopper) {
    const auto& f = r.fill;
    j["fill"] = {{"grains_small", f.n_small},
                 {"grains_big", f.n_big},
                 {"mass_fraction_big", f.mass_fraction_big},
                 {"pour_time_s", f.pour_time_s},
                 {"settle_time_s", f.settle_time_s},
                 {"settled", f.settled},
                 {"ke_per_grain_mS_gstar_dS", f.ke_per_grain},
                 {"pile_top_mm", f.pile_top_m * 1e3},
                 {"bulk_packing_fraction", f.bulk_packing},
                 {"bulk_region_mm", {f.bulk_region[0] * 1e3, f.bulk_region[1] * 1e3, f.bulk_region[2] * 1e3,
                                     f.bulk_region[3] * 1e3}},
                 {"pile_from", f.pile_from}};
  }
  j["series"] = {{"t_s", r.t_s}, {"kinetic_energy_J", r.kinetic_energy_j}};
  json summary;
  summary["grains"] = r.grains;
  if (s.kind == SceneKind::hopper && !r.flow_rate.empty()) {
    j["series"]["outlet_flow_rate_mS_per_s"] = r.flow_rate;
    summary["outlet_flow_rate"] = {{"mean", r.flow.mean},          {"stderr", r.flow.stderr_},
                                   {"unit", "m_S/s"},              {"blocks", r.flow.blocks},
                                   {"first_half", r.flow.first_half}, {"second_half", r.flow.second_half},
                                   {"steady", r.flow.steady},      {"kg_per_s", r.flow.mean * s.small_mass()}};
    summary["bulk_packing_fraction"] = r.fill.bulk_packing;
  }
  const Snapshot& fs = r.final_state;
  if (s.kind == SceneKind::free && fs.size() <= 100) {  // validation scenes: the grains' end state
    json g = json::array();
    for (std::size_t k = 0; k < fs.size(); ++k)
      g.push_back({{"id", fs.id[k]}, {"x_mm", fs.x[k] * 1e3}, {"y_mm", fs.y[k] * 1e3}, {"vx_m_s", fs.vx[k]},
                   {"vy_m_s", fs.vy[k]}, {"omega_rad_s", fs.omega[k]}});
    summary["final_grains"] = g;
  }
  j["summary"] = summary;
  j["timing"] = {{"steps", r.steps},
                 {"wall_s", r.wall_s},
                 {"measured_wall_s", r.measured_wall_s},
                 {"particle_steps_per_s", r.particle_steps_per_s},
                 {"recycled", r.recycled}};
  j["snapshots"] = r.snapshots;
  return j;
}

void write_results(const std::string& path, const nlohmann::json& j) { write_atomic_text(path, j.dump(1) + "\n"); }

}  // namespace hopper
