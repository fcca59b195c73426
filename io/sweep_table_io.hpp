// The sweep table (table.json, table.csv, table.md in a sweep's folder): one row model,
// rendered three ways by the one writer here, read back (JSON) by the one reader here
// (`hopper compare`; the Python figures read the runs' results.json themselves).
//
// Replicas: a row is one run; the runs of one point (`point`, the same for its N replicas,
// `replica` 0 ... N-1) carry the point's pooled numbers (io/replica_pool_record.hpp), the
// same on each of its rows: JSON "point_flow" and "point_key_area_flow" objects, CSV the
// point_flow_* and point_key_area_flow_* columns, Markdown a table of points. Tables written
// before replicas have neither: each row is read as its own point of one pile (the pool of
// its block error, flagged "block_one_pile"), so every consumer sees one row model.
//
// Run paths travel with the table: "dir" and "results" are written relative to the
// table's folder (a copied or committed sweep stays readable). The reader resolves them
// relative to the table file; tables written before (paths relative to where the sweep
// ran, or absolute) are still read: a run is looked for first inside the table's folder
// (the path under it, then the run folder's basename under it or under runs/, where
// committed studies keep their runs), then as given. Inside-first so that a committed
// copy is never silently read from the place it was copied from.
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/beverloo_io.hpp"
#include "io/replica_pool_record.hpp"

namespace hopper {

struct SweepTableRow {
  std::string name, engine;
  std::string dir, results;  // written: relative to the table's folder; read: resolved paths
  bool ok = false;
  std::string error;
  std::vector<std::string> overrides;
  double outlet_mm = 0, big_mass_fraction = 0, size_ratio = 0;
  std::uint64_t seed = 0;
  double flow = NAN, flow_err = NAN;  // outlet flow rate, m_S/s
  bool steady = false, clogged = false;
  double key_area_flow = NAN, key_area_flow_err = NAN, key_area_packing = NAN, key_area_vn = NAN;
  double critical_height_mm = NAN, critical_height_err_mm = NAN, bulk_packing = NAN, wall_s = NAN;
  // What critical_height_mm is (measure/columns.hpp): crossing, lower_bound (H_c >= the
  // value, no error bar), uniform, none; "" when not known (a table of older results).
  std::string critical_height_kind;
  // Why a number of a done row is absent, by its JSON key ("critical_height_mm": "needs
  // columns B and E inside the hopper"): JSON null + this reason, CSV an empty cell + the
  // `missing` column, Markdown the reason in the cell. A row not done has no numbers: `error`.
  std::map<std::string, std::string> missing;
  // The point this run is a replica of (its own name for a sweep of one pile per point),
  // and the point's replicas pooled: the ones that finished, did not clog and were steady
  // (what a Beverloo fit admits), so that the table and the fits say the same.
  std::string point;
  int replica = 0;
  ReplicaPool point_flow, point_key_area_flow;
  // Adaptive replicas (a sweep with replicas_target, physics.md §6.11): the point's outcome,
  // the same on each of its rows; adaptive_stop "" in a sweep of fixed N (nothing written).
  // Stops: "target" (>= 3 replicas pooled to rel_err <= target), "cap" (max runs made),
  // "not_done" (a run did not finish), "more" (a merge before the sweep ended).
  std::string adaptive_stop, adaptive_quantity;
  double adaptive_target = NAN, adaptive_rel_err = NAN;
  int adaptive_runs = 0, adaptive_replicas = 0, adaptive_max = 0;
};

// Adaptive replicas: "adaptive replicas: M of P points met the target T (...); C stopped at the
// cap of X runs"; "" for a sweep of fixed N.
std::string adaptive_summary(const std::vector<SweepTableRow>& rows);

// The pool of a single run (a table written before replicas): its value and block error.
ReplicaPool one_pile_pool(double value, double block_err);

// A Beverloo group as table.md lists it: a fit, or why it failed.
struct BeverlooTableLine {
  BeverlooFitRecord fit;  // engine, x_b and size_ratio name the group either way
  std::string failed;     // "": fitted
};

std::string sweep_table_json(const std::vector<SweepTableRow>& rows);
std::string sweep_table_csv(const std::vector<SweepTableRow>& rows);
// The rows, then the fits' table when any group was fitted.
std::string sweep_table_markdown(const std::vector<SweepTableRow>& rows, const std::vector<BeverlooTableLine>& fits);

// Writes dir/table.json, table.csv, table.md and (when a group was fitted) beverloo.json;
// returns the Markdown.
std::string write_sweep_table(const std::string& dir, const std::vector<SweepTableRow>& rows,
                              const std::vector<BeverlooTableLine>& fits);

// A run directory as the table names it, relative to the table's folder when it lies below.
std::string table_relative(const std::string& table_dir, const std::string& run_dir);

// Reads table.json (a path to it, or its folder); InputError naming the file and the row
// for anything but an array of rows with a "name" and "dir" or "results".
std::vector<SweepTableRow> read_sweep_table(const std::string& path);

// A run directory named by a study file in `study_dir` (see above): the first candidate that
// exists, else the path relative to the study's folder.
std::filesystem::path resolve_run_dir(const std::filesystem::path& study_dir, const std::string& given);

}  // namespace hopper
