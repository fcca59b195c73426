#include "study/tradeoff.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/material.hpp"
#include "core/scene_reader.hpp"
#include "run/engines.hpp"
#include "io/atomic_file.hpp"
#include "run/run.hpp"
#include "study/sweep.hpp"

#include <fstream>

namespace hopper {
namespace {

struct Probe {
  double restitution = NAN, energy_drift = NAN;
};

// Two small grains head-on at the scene's impact-speed bound, with the scene's material
// and time step: the measured restitution, and at e = 1, mu = 0 the relative energy error.
Probe collision_probe(const Scene& base, Engine engine) {
  Probe p;
  const double d = base.grains.small_diameter_m, v = impact_speed(base);
  auto make = [&](double e) {
    Scene s = base;
    s.kind = SceneKind::free;
    s.source = base.source + " (two-grain probe)";
    s.gravity.g_m_s2 = 0;
    s.material.restitution = e;
    s.walls.clear();
    s.grains_init = {{-0.5 * d - 0.05 * d, 0, 0.5 * v, 0, 0, d}, {0.5 * d + 0.05 * d, 0, -0.5 * v, 0, 0, d}};
    s.domain = {-20 * d, 20 * d, -20 * d, 20 * d};
    s.run.duration_s = 0;
    s.output.snapshot_interval_s = 0;
    return s;
  };
  auto collide = [&](const Scene& s, double& energy_ratio) {
    auto sim = make_engine(s, engine, 1);
    Snapshot snap;
    sim->snapshot(snap);
    const double e0 = sim->kinetic_energy();
    const double t_c = stability(s).contact_time_s;
    // Close the gap, collide, separate: at least 50 of the engine's own steps (Box2D's are long).
    const double step = engine == Engine::box2d ? s.box2d.dt_s : s.time.dt_s;
    sim->advance(std::max(0.1 * d / v + 3 * t_c, 50 * step));
    sim->snapshot(snap);
    energy_ratio = sim->kinetic_energy() / e0;
    return (snap.vx[1] - snap.vx[0]) / v;
  };
  try {
    double ratio = 0;
    p.restitution = collide(make(base.material.restitution), ratio);
    Scene el = make(1.0);
    el.material.friction = el.material.wall_friction = 0;
    collide(el, ratio);
    p.energy_drift = std::abs(ratio - 1.0);
  } catch (const std::exception&) {
  }
  return p;
}

}  // namespace

std::vector<TradeSetting> default_ladder(const std::string& scene_path, const std::vector<std::string>& base,
                                         const LadderOptions& lo) {
  const Scene s = read_scene(scene_path, base);
  const double tr = stability(s).rayleigh_time_s, dt = s.time.dt_s, e = s.material.youngs_modulus_pa;
  std::vector<TradeSetting> l;
  // Time steps as fractions of the Rayleigh time, smallest first: the first row is the reference.
  std::vector<double> fracs = lo.dt_fractions;
  const double own = dt / tr;
  fracs.push_back(own);
  std::sort(fracs.begin(), fracs.end());
  fracs.erase(std::unique(fracs.begin(), fracs.end(), [](double a, double b) { return std::abs(a - b) < 1e-3 * b; }),
              fracs.end());
  for (double f : fracs) {
    const bool scene_dt = std::abs(f - own) < 1e-3 * own;
    std::string note = f == fracs.front() ? "reference: smallest time step" : "";
    if (scene_dt) note += note.empty() ? "the scene as given" : "; the scene as given";
    if (f > s.time.max_dt_fraction_rayleigh * (1 + 1e-9)) note += "past the limit (allow_unstable)";
    l.push_back({fmt::format("dt = {:.3g} t_R{}", f, scene_dt ? " (scene)" : ""), Engine::dem,
                 scene_dt ? std::vector<std::string>{}
                          : std::vector<std::string>{fmt::format("time.dt_s={:.6g}", f * tr), "time.allow_unstable=true"},
                 note, l.size() > 0});
  }
  for (double soft : {10.0, 100.0})  // t_R ~ 1/sqrt(E): dt grows with sqrt(soft) at the same fraction
    l.push_back({fmt::format("E / {:g}, dt x {:.3g}", soft, std::sqrt(soft)), Engine::dem,
                 {fmt::format("material.youngs_modulus_pa={:.6g}", e / soft),
                  fmt::format("material.wall_youngs_modulus_pa={:.6g}", s.material.wall_youngs_modulus_pa / soft),
                  fmt::format("time.dt_s={:.6g}", dt * std::sqrt(soft))},
                 "softened grains, same dt / t_R", true});
  // Model only what the scene needs: what leaving out friction saves, what snapshot files cost.
  l.push_back({"mu = 0 (no springs, no rotation)", Engine::dem, {"material.friction=0", "material.wall_friction=0"},
               "another physics: shows the cost of the tangential model", true, false, true});
  if (s.kind == SceneKind::hopper) {
    const double hb = s.hopper.baffle_height_m, hp = s.fill.fill_height_m;
    for (double f : {0.7, 0.5})
      l.push_back({fmt::format("fill x {:g}", f), Engine::dem,
                   {fmt::format("fill.fill_height_mm={:.6g}", 1e3 * (hb + f * (hp - hb)))},
                   "lower fill: fewer grains"});
    if (lo.snapshot_row)
      l.push_back({"snapshot files every sample", Engine::dem, {fmt::format("output.snapshot_interval_s={:.6g}",
                                                                     s.run.sample_interval_s)},
                 "the cost of writing CSV + VTP force maps", true, true, true});
    l.push_back({"Box2D (rigid limit)", Engine::box2d, {}, "rigid bodies, scaled units"});
  }
  return l;
}

void finish_rows(std::vector<TradeRow>& rows) {
  if (rows.empty()) return;
  const TradeRow& ref = rows.front();
  for (auto& r : rows) {
    if (!r.ok || !ref.ok) continue;
    r.flow_dev = r.flow - ref.flow;
    r.flow_dev_err = std::hypot(r.flow_err, ref.flow_err);
    r.packing_dev = r.packing - ref.packing;
  }
  // Pareto front on (cost, |flow - reference|) over the approximations of the scene's model
  // (rows that change the physics or only add output are shown, not ranked).
  auto ranked = [](const TradeRow& r) { return r.ok && !r.setting.informational; };
  for (auto& r : rows) {
    r.pareto = ranked(r);
    for (const auto& o : rows)
      if (r.pareto && &o != &r && ranked(o) && o.wall_per_sim_s <= r.wall_per_sim_s &&
          std::abs(o.flow_dev) <= std::abs(r.flow_dev) &&
          (o.wall_per_sim_s < r.wall_per_sim_s || std::abs(o.flow_dev) < std::abs(r.flow_dev)))
        r.pareto = false;
  }
}

std::vector<TradeRow> recompute_tradeoff(const std::string& scene_path, const std::vector<std::string>& base,
                                         const std::string& out_dir) {
  std::ifstream in(out_dir + "/tradeoff.json");
  if (!in) throw SceneError(out_dir + "/tradeoff.json: cannot open");
  const auto j = nlohmann::json::parse(in);
  const auto ladder = default_ladder(scene_path, base);  // the flags of rows written before they were stored
  std::vector<TradeRow> rows;
  for (const auto& e : j) {
    TradeRow r;
    const auto engine = parse_engine(e["engine"].get<std::string>());
    if (!engine)
      throw SceneError(fmt::format("{}/tradeoff.json: engine {} is not one of {}", out_dir, e["engine"].dump(),
                                   engine_list(", ")));
    r.setting = {e["setting"], *engine, e["overrides"].get<std::vector<std::string>>(), e["note"],
                 false, false, e.value("informational", false)};
    for (const auto& l : ladder)
      if (l.name == r.setting.name && !e.contains("informational")) r.setting.informational = l.informational;
    r.ok = e["ok"], r.error = e["error"], r.dt_fraction_rayleigh = e["dt_fraction_rayleigh"];
    r.wall_per_sim_s = e["wall_per_sim_s"], r.total_wall_s = e["total_wall_s"];
    r.flow = e["flow_mS_per_s"], r.flow_err = e["flow_err"], r.packing = e["packing"];
    if (r.ok) {
      auto ov = base;
      ov.insert(ov.end(), r.setting.overrides.begin(), r.setting.overrides.end());
      const Probe p = collision_probe(read_scene(scene_path, ov), r.setting.engine);
      r.restitution = p.restitution, r.energy_drift = p.energy_drift;
    }
    rows.push_back(r);
  }
  finish_rows(rows);
  return rows;
}

std::vector<TradeRow> run_tradeoff(const std::string& scene_path, const std::vector<std::string>& base,
                                   const std::vector<TradeSetting>& ladder, const std::string& out_dir, int threads,
                                   bool progress, const std::string& pile, const volatile std::sig_atomic_t* stop) {
  // One run at a time: the cost of each row is measured with the other core idle.
  SweepOptions o;
  o.scene_path = scene_path, o.base = base, o.out_dir = out_dir, o.jobs = 1, o.threads = threads;
  o.progress = progress, o.stop = stop;
  std::vector<SweepRow> sweep;
  std::vector<TradeRow> rows(ladder.size());
  std::vector<std::size_t> sweep_row(ladder.size(), SIZE_MAX);
  std::string ref_pile = pile;
  for (std::size_t k = 0; k < ladder.size(); ++k) {
    rows[k].setting = ladder[k];
    auto ov = base;
    ov.insert(ov.end(), ladder[k].overrides.begin(), ladder[k].overrides.end());
    try {
      const Scene s = read_scene(scene_path, ov);
      rows[k].dt_fraction_rayleigh = stability(s).dt_fraction_rayleigh;
      require_stable(s);
      if (ladder[k].engine == Engine::box2d) make_engine(s, Engine::box2d, 1);  // refused settings fail here, not in a process
      SweepRow r{fmt::format("run_{:02d}", k), std::string(engine_name(ladder[k].engine)), ladder[k].overrides, ladder[k].snapshots, "", false, "", 0};
      if (s.kind == SceneKind::hopper && k == 0 && ref_pile.empty()) ref_pile = shared_pile_path(o, r);
      if (s.kind == SceneKind::hopper && (k == 0 || ladder[k].reuse_pile)) r.pile = ref_pile, r.pile_any_fill = true;
      if (k == 0 && pile.empty()) r.pile.clear(), r.pile_any_fill = false;  // the reference makes the shared pile
      sweep_row[k] = sweep.size();
      sweep.push_back(r);
    } catch (const std::exception& e) {
      rows[k].error = e.what();
    }
  }
  const auto runs = run_sweep(o, sweep);
  for (std::size_t k = 0; k < ladder.size(); ++k) {
    if (sweep_row[k] == SIZE_MAX) continue;
    const SweepRun& run = runs[sweep_row[k]];
    TradeRow& row = rows[k];
    if (!run.ok) {
      row.error = run.error;
      continue;
    }
    const Results& r = run.results;
    row.ok = true;
    row.wall_per_sim_s = r.timing.measured_wall_s / (r.timing.measured_sim_s > 0 ? r.timing.measured_sim_s : 1);
    row.total_wall_s = r.timing.wall_s;
    row.flow = r.outlet_flow().mean, row.flow_err = r.outlet_flow().stderr_, row.packing = r.bulk_packing();
    auto ov = base;
    ov.insert(ov.end(), ladder[k].overrides.begin(), ladder[k].overrides.end());
    const Probe p = collision_probe(read_scene(scene_path, ov), ladder[k].engine);
    row.restitution = p.restitution, row.energy_drift = p.energy_drift;
  }
  finish_rows(rows);
  return rows;
}

std::string tradeoff_markdown(const std::vector<TradeRow>& rows) {
  std::string md =
      "| setting | engine | dt/t_R | cost (wall s per sim s) | flow (m_S/s) | flow - ref | packing | packing - ref | "
      "restitution | energy error (e=1) | Pareto |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows) {
    if (!r.ok) {
      md += fmt::format("| {} | {} | {:.3g} | failed: {} | | | | | | | |\n", r.setting.name, engine_name(r.setting.engine),
                        r.dt_fraction_rayleigh, r.error.substr(0, 160));
      continue;
    }
    md += fmt::format("| {} | {} | {:.3g} | {:.1f} | {:.1f} +- {:.1f} | {:+.1f} +- {:.1f} | {:.4f} | {:+.4f} | {:.4f} | "
                      "{:.2e} | {} |\n",
                      r.setting.name, engine_name(r.setting.engine), r.dt_fraction_rayleigh, r.wall_per_sim_s, r.flow, r.flow_err,
                      r.flow_dev, r.flow_dev_err, r.packing, r.packing_dev, r.restitution, r.energy_drift,
                      r.pareto ? "yes" : r.setting.informational ? "(not ranked)" : "");
  }
  return md;
}

void write_tradeoff(const std::string& out_dir, const std::vector<TradeRow>& rows) {
  nlohmann::json j = nlohmann::json::array();
  std::string csv =
      "setting,engine,ok,dt_fraction_rayleigh,wall_per_sim_s,total_wall_s,flow,flow_err,flow_dev,flow_dev_err,packing,"
      "packing_dev,restitution,energy_drift,pareto,informational\n";
  for (const auto& r : rows) {
    j.push_back({{"setting", r.setting.name}, {"engine", engine_name(r.setting.engine)}, {"overrides", r.setting.overrides},
                 {"note", r.setting.note}, {"informational", r.setting.informational}, {"ok", r.ok}, {"error", r.error},
                 {"dt_fraction_rayleigh", r.dt_fraction_rayleigh}, {"wall_per_sim_s", r.wall_per_sim_s},
                 {"total_wall_s", r.total_wall_s}, {"flow_mS_per_s", r.flow}, {"flow_err", r.flow_err},
                 {"flow_dev", r.flow_dev}, {"flow_dev_err", r.flow_dev_err}, {"packing", r.packing},
                 {"packing_dev", r.packing_dev}, {"restitution", r.restitution}, {"energy_drift", r.energy_drift},
                 {"pareto", r.pareto}});
    csv += fmt::format("\"{}\",{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{},{}\n",
                       r.setting.name, engine_name(r.setting.engine), r.ok, r.dt_fraction_rayleigh, r.wall_per_sim_s,
                       r.total_wall_s, r.flow, r.flow_err, r.flow_dev, r.flow_dev_err, r.packing, r.packing_dev,
                       r.restitution, r.energy_drift, r.pareto, r.setting.informational);
  }
  write_atomic_text(out_dir + "/tradeoff.json", j.dump(1) + "\n");
  write_atomic_text(out_dir + "/tradeoff.csv", csv);
  write_atomic_text(out_dir + "/tradeoff.md", tradeoff_markdown(rows));
}

}  // namespace hopper
