#include "study/sweep_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/scene_reader.hpp"
#include "io/sweep_table_io.hpp"
#include "measure/beverloo_fit.hpp"
#include "measure/beverloo_profile.hpp"
#include "measure/replica_stats.hpp"

namespace hopper {
namespace {

// Why an estimate of the results has no mean (or, `err`, no error bar).
std::string estimate_gap(const Results& res, const std::string& meas, const std::string& key, bool err) {
  const auto m = res.measurements.find(meas);
  if (m == res.measurements.end()) return fmt::format("not measured (no {} measurement)", meas);
  const auto e = m->second.estimates.find(key);
  if (e == m->second.estimates.end()) return fmt::format("not measured ({} has no {})", meas, key);
  if (!std::isfinite(e->second.mean)) return "no measured sample had one";
  if (err && e->second.blocks < 2) return "fewer samples than blocks: no error bar";
  return err ? "no error bar" : "not measured";
}

// H_c: its kind and the reason for an absent value or error bar (measure/columns.hpp);
// results written before the kind existed say only critical_height_at_top.
void critical_height(const Results& res, SweepTableRow& w) {
  const auto m = res.measurements.find("columns");
  if (m == res.measurements.end()) {
    w.critical_height_kind = "none";
    w.missing["critical_height_mm"] = "not measured (no columns measurement)";
    return;
  }
  const auto& x = m->second.extra;
  const std::string note = x.value("critical_height_note", "");
  w.critical_height_kind = x.value("critical_height_kind", "");
  if (w.critical_height_kind.empty())
    w.critical_height_kind = x.value("critical_height_at_top", false) ? "lower_bound"
                             : std::isfinite(w.critical_height_mm) ? "crossing" : "none";
  if (w.critical_height_kind == "lower_bound") {
    w.critical_height_err_mm = NAN;  // older results wrote 0: every block was at the top too
    w.missing["critical_height_err_mm"] = "a lower bound: E and B differ up to the top cell";
  }
  if (!std::isfinite(w.critical_height_mm))
    w.missing["critical_height_mm"] = note.empty() ? "no crossing found" : note;
  else if (!std::isfinite(w.critical_height_err_mm) && !w.missing.count("critical_height_err_mm"))
    w.missing["critical_height_err_mm"] = note.empty() ? "no error bar" : note;
}

SweepTableRow table_row(const SweepRun& r, const Scene& s, const std::string& out_dir) {
  SweepTableRow w;
  w.name = r.row.name, w.engine = r.row.engine, w.ok = r.ok, w.error = r.error, w.overrides = r.row.overrides;
  w.dir = table_relative(out_dir, r.dir), w.results = w.dir + "/results.json";
  w.outlet_mm = s.hopper.outlet_m * 1e3, w.big_mass_fraction = s.grains.big_mass_fraction;
  w.size_ratio = s.grains.size_ratio, w.seed = s.seed;
  w.point = r.row.point.empty() ? r.row.name : r.row.point, w.replica = r.row.replica;
  if (!r.ok) return w;
  const Results& res = r.results;
  const Estimate &q = res.outlet_flow(), &kq = res.estimate("key_area", "flow_rate");
  w.flow = q.mean, w.flow_err = q.stderr_, w.steady = q.steady;
  w.clogged = res.value("outlet_flow", "clogged") > 0 || res.value("clogging", "clogged_at_end") > 0;
  w.key_area_flow = kq.mean, w.key_area_flow_err = kq.stderr_;
  w.key_area_packing = res.estimate("key_area", "packing_fraction").mean;
  w.key_area_vn = res.estimate("key_area", "normal_velocity").mean;
  w.critical_height_mm = res.value("columns", "critical_height_mm");
  w.critical_height_err_mm = res.value("columns", "critical_height_err_mm");
  w.bulk_packing = res.bulk_packing(), w.wall_s = res.timing.wall_s;
  critical_height(res, w);
  const auto gap = [&](const char* column, double v, const char* meas, const char* key, bool err) {
    if (!std::isfinite(v)) w.missing[column] = estimate_gap(res, meas, key, err);
  };
  gap("flow_mS_per_s", w.flow, "outlet_flow", "flow_rate", false);
  gap("flow_err", w.flow_err, "outlet_flow", "flow_rate", true);
  gap("key_area_flow_mS_per_s", w.key_area_flow, "key_area", "flow_rate", false);
  gap("key_area_flow_err", w.key_area_flow_err, "key_area", "flow_rate", true);
  gap("key_area_packing", w.key_area_packing, "key_area", "packing_fraction", false);
  gap("key_area_vn_m_s", w.key_area_vn, "key_area", "normal_velocity", false);
  if (!std::isfinite(w.bulk_packing)) w.missing["bulk_packing"] = "not measured (no bulk_packing measurement)";
  return w;
}

// A replica a point's pool admits: finished, not clogged, steady (as a Beverloo fit admits).
bool poolable(const SweepTableRow& w) { return w.ok && !w.clogged && w.steady; }

// Each point's replicas pooled (measure/replica_stats.hpp), written on each of its rows.
void pool_points(std::vector<SweepTableRow>& rows) {
  std::map<std::string, std::vector<SweepTableRow*>> points;
  for (auto& w : rows) points[w.point].push_back(&w);
  for (auto& [name, members] : points) {
    std::vector<double> q, qe, k, ke;
    for (const SweepTableRow* w : members)
      if (poolable(*w))
        q.push_back(w->flow), qe.push_back(w->flow_err), k.push_back(w->key_area_flow),
            ke.push_back(w->key_area_flow_err);
    const ReplicaPool pq = pool_replicas(q, qe), pk = pool_replicas(k, ke);
    for (SweepTableRow* w : members) w->point_flow = pq, w->point_key_area_flow = pk;
  }
}

// Why a point has no flow to fit: its first replica's reason (all replicas were left out).
const char* point_gap(const std::vector<const SweepTableRow*>& replicas) {
  for (const SweepTableRow* w : replicas) {
    if (!w->ok) continue;
    return w->clogged ? "clogged" : !w->steady ? "not steady" : "no error bar";
  }
  return "not done";
}

// The fit of these points and its profile-likelihood interval, as a refit record.
BeverlooRefit refit(const std::vector<BeverlooPoint>& pts, double g, double d) {
  BeverlooRefit r;
  try {
    const BeverlooFit b = fit_beverloo(pts, g, d);
    r.c = b.c, r.c_err = b.c_err, r.k = b.k, r.k_err = b.k_err;
    r.chi2 = b.chi2, r.ndf = b.ndf, r.p_value = b.p_value, r.points = b.points_used;
    const BeverlooProfile p = profile_k(pts, g, d);
    r.k_lo = p.k_lo, r.k_hi = p.k_hi;
  } catch (const std::invalid_argument& e) {
    r.failed = e.what();
  }
  return r;
}

// The issue-20 additions: which errors the points carried, k's profile interval, k without
// the smallest flowing outlet (where the law is least sure to hold: a few grains across,
// intermittent flow), and the key-area Q fitted the same way (the paper fits the key area).
void honest_errors(BeverlooFitRecord& f, const std::vector<BeverlooPoint>& pts, const std::vector<std::string>& used,
                   const std::vector<BeverlooPoint>& key_pts, double g, double d) {
  std::map<std::string, int> kinds;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].included) ++kinds[used[i]];
  for (const auto& [k, n] : kinds)
    f.error_used += kinds.size() == 1 ? k : fmt::format("{}{} x {}", f.error_used.empty() ? "" : ", ", k, n);
  try {
    const BeverlooProfile p = profile_k(pts, g, d);
    f.k_profile = p.k, f.k_lo = p.k_lo, f.k_hi = p.k_hi;
  } catch (const std::invalid_argument&) {  // the fit itself failed the same way: said there
  }
  const auto smallest = std::min_element(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.included != b.included ? a.included : a.outlet_m < b.outlet_m;  // included first, then by D
  });
  if (f.points >= 4) {
    std::vector<BeverlooPoint> rest = pts;
    rest[std::size_t(smallest - pts.begin())].included = false;
    f.drop_smallest = refit(rest, g, d);
    f.drop_smallest->dropped_outlet_mm = smallest->outlet_m * 1e3;
  }
  if (std::any_of(key_pts.begin(), key_pts.end(), [](const auto& p) { return p.included; }))
    f.key_area = refit(key_pts, g, d);
}

// A point of a fit from a pool: excluded (with the replicas' reason) when nothing was pooled.
BeverlooPoint fit_point(double outlet_m, const ReplicaPool& q, const std::vector<const SweepTableRow*>& replicas) {
  BeverlooPoint p{outlet_m, q.mean, q.err, true, ""};
  if (q.replicas == 0) p.included = false, p.reason = point_gap(replicas);
  else if (!(q.mean > 0 && q.err > 0)) p.included = false, p.reason = "no error bar";
  return p;
}

// One group's fit (measure/beverloo_fit.hpp), one point per sweep point: its replicas'
// pooled Q and error (clogged, unsteady, unfinished replicas left out of the pool).
BeverlooTableLine fit_group(const std::vector<std::pair<const SweepTableRow*, const Scene*>>& members) {
  const Scene& s = *members.front().second;
  BeverlooTableLine l;
  l.fit.engine = members.front().first->engine;
  l.fit.x_b = s.grains.big_mass_fraction, l.fit.size_ratio = s.grains.size_ratio;
  const double d = mass_mean_diameter(s.grains.big_mass_fraction, s.grains.small_diameter_m, s.big_diameter());
  l.fit.d_mm = d * 1e3;
  std::vector<BeverlooPoint> pts;
  std::vector<std::string> order;  // the points in the rows' order
  std::map<std::string, std::vector<const SweepTableRow*>> points;
  std::map<std::string, double> outlet;
  for (const auto& [w, scene] : members) {
    if (!points.count(w->point)) order.push_back(w->point);
    points[w->point].push_back(w), outlet[w->point] = scene->hopper.outlet_m;
  }
  std::vector<BeverlooPoint> key_pts;
  std::vector<std::string> used;
  for (const auto& name : order) {
    const SweepTableRow& w = *points[name].front();
    pts.push_back(fit_point(outlet[name], w.point_flow, points[name]));
    key_pts.push_back(fit_point(outlet[name], w.point_key_area_flow, points[name]));
    used.push_back(w.point_flow.error_used);
  }
  try {
    const BeverlooFit b = fit_beverloo(pts, s.gravity.effective(), d);
    BeverlooFitRecord& f = l.fit;
    f.c = b.c, f.c_err = b.c_err, f.k = b.k, f.k_err = b.k_err, f.cov_c_k = b.cov_c_k;
    f.chi2 = b.chi2, f.ndf = b.ndf, f.p_value = b.p_value, f.points = b.points_used;
    for (const auto& p : b.excluded) f.excluded.push_back({p.outlet_m * 1e3, p.reason});
    if (b.free_exponent)
      f.free_exponent = BeverlooFreeExponent{b.free_exponent->n, b.free_exponent->n_err, b.free_exponent->k,
                                             b.free_exponent->k_err, b.free_exponent->converged};
    honest_errors(f, pts, used, key_pts, s.gravity.effective(), d);
  } catch (const std::invalid_argument& e) {
    l.failed = e.what();
  }
  return l;
}

// The table's rows of these runs, and their scenes.
std::vector<SweepTableRow> table_rows(const SweepFile& f, const std::string& out_dir, const std::vector<SweepRun>& runs,
                                      std::vector<Scene>& scenes) {
  std::vector<SweepTableRow> rows;
  scenes.reserve(runs.size());
  for (const SweepRun& r : runs) {
    auto ov = f.base;
    ov.insert(ov.end(), r.row.overrides.begin(), r.row.overrides.end());
    scenes.push_back(read_scene(f.scene_path, ov));
    rows.push_back(table_row(r, scenes.back(), out_dir));
  }
  return rows;
}

std::map<std::string, ReplicaDecision> decide_points(const SweepFile& f, const std::vector<SweepTableRow>& rows) {
  std::map<std::string, std::vector<ReplicaRunValue>> points;
  const bool key_area = f.replicas_quantity == "key_area_flow";
  for (const auto& w : rows)
    points[w.point].push_back({key_area ? w.key_area_flow : w.flow, key_area ? w.key_area_flow_err : w.flow_err,
                               poolable(w), w.ok});
  std::map<std::string, ReplicaDecision> out;
  for (const auto& [name, v] : points) out[name] = decide_replicas(v, f.replicas_target, f.replicas_max);
  return out;
}

}  // namespace

std::map<std::string, ReplicaDecision> adaptive_decisions(const SweepFile& f, const std::string& out_dir,
                                                          const std::vector<SweepRun>& runs) {
  std::vector<Scene> scenes;
  return decide_points(f, table_rows(f, out_dir, runs, scenes));
}

std::string merge_sweep(const SweepFile& f, const std::string& out_dir, const std::vector<SweepRun>& runs) {
  std::vector<Scene> scenes;
  std::vector<SweepTableRow> rows = table_rows(f, out_dir, runs, scenes);
  pool_points(rows);
  if (f.adaptive()) {
    const auto decisions = decide_points(f, rows);
    for (auto& w : rows) {
      const ReplicaDecision& d = decisions.at(w.point);
      w.adaptive_stop = d.stop, w.adaptive_quantity = f.replicas_quantity, w.adaptive_target = f.replicas_target;
      w.adaptive_max = f.replicas_max, w.adaptive_runs = d.runs, w.adaptive_replicas = d.replicas;
      w.adaptive_rel_err = d.rel_err;
    }
  }
  // Beverloo: groups of runs that differ only in D (and the seed: seeds are pooled), i.e.
  // the same engine and the same scene once the outlet, the seed and the run windows are
  // set aside. Anything else that differs (W, fill, dt, material, the measurements made)
  // makes another group: runs of two widths are two curves, not one.
  using Key = std::tuple<std::string, double, double, std::string>;
  std::map<Key, std::vector<std::pair<const SweepTableRow*, const Scene*>>> groups;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Scene rest = scenes[i];
    rest.hopper.outlet_m = 0, rest.seed = 0, rest.run = Scene{}.run, rest.output = Scene{}.output;
    groups[{rows[i].engine, rest.grains.big_mass_fraction, rest.grains.size_ratio, canonical_toml(rest)}].push_back(
        {&rows[i], &scenes[i]});
  }
  std::vector<BeverlooTableLine> fits;
  for (const auto& [key, members] : groups) {
    std::map<double, int> outlets;  // a fit needs three outlets with included points
    for (const auto& [w, s] : members)
      if (w->point_flow.mean > 0 && w->point_flow.err > 0) outlets[s->hopper.outlet_m]++;
    if (outlets.size() >= 3) fits.push_back(fit_group(members));
  }
  return write_sweep_table(out_dir, rows, fits);
}

}  // namespace hopper
