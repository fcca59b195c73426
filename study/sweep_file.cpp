#include "study/sweep_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "core/input_error.hpp"
#include "core/scene_reader.hpp"
#include "measure/replica_stats.hpp"
#include "run/engines.hpp"
#include "study/replica_seeds.hpp"

namespace hopper {
namespace {

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& what) {
  throw InputError(fmt::format("{}: {}: {}", file, key, what));
}

// A TOML value as the text of a --set value (numbers, booleans, strings).
std::string value_text(const toml::node& n, const std::string& file, const std::string& key) {
  if (auto s = n.as_string()) return s->get();
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto d = n.as_floating_point()) return fmt::format("{}", d->get());  // shortest round-trip form
  fail(file, key, "must be a number, a boolean or a string");
}

// A directory name from a value: 10 -> "10", 0.5 -> "0.5", "paper" -> "paper".
std::string name_part(const std::string& key, const std::string& v) {
  std::string k = key.substr(key.find('.') + 1), out = k + "-" + v;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
  return out;
}

toml::table parse_toml(const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) throw InputError(path + ": is a directory, not a sweep file");
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    if (!fs::exists(path)) throw InputError(path + ": no such file");
    throw InputError(fmt::format("{}:{}:{}: TOML parse error: {}", path, src.begin.line, src.begin.column,
                                 e.description()));
  }
}

// `engines`: names of run/engines.hpp's list (default: the DEM engine alone).
std::vector<std::string> read_engines(const toml::table& t, const std::string& path) {
  std::vector<std::string> engines = {std::string(engine_name(Engine::dem))};
  if (auto* e = t["engines"].as_array()) {
    engines.clear();
    for (const auto& n : *e) {
      const auto s = n.value<std::string>();
      if (!s || !parse_engine(*s)) fail(path, "engines", "each must be \"" + engine_list("\" or \"") + "\"");
      engines.push_back(*s);
    }
    if (engines.empty()) fail(path, "engines", "must name at least one engine");
  } else if (t.contains("engines")) {
    fail(path, "engines", "must be an array, e.g. [\"dem\", \"box2d\"]");
  }
  return engines;
}

// `where`: the key's table as the message names it ("slurm.").
int int_in(const toml::table& t, const std::string& path, const char* key, int lo, int hi, int def,
           const std::string& where = "") {
  if (!t.contains(key)) return def;
  const auto v = t[key].value<std::int64_t>();
  if (!v || *v < lo || *v > hi || !t[key].is_integer())
    fail(path, where + key, fmt::format("must be an integer in [{}, {}]", lo, hi));
  return int(*v);
}

// A table of "section.key" = value as --set strings.
std::vector<std::string> read_sets(const toml::node* n, const std::string& path, const std::string& where) {
  std::vector<std::string> out;
  if (!n) return out;
  const auto* tab = n->as_table();
  if (!tab) fail(path, where, "must be a table of \"section.key\" = value");
  for (const auto& [k, v] : *tab) {
    const std::string key(k.str());
    if (key.find('.') == std::string::npos) fail(path, where + "." + key, "keys are \"section.key\"");
    out.push_back(key + "=" + value_text(v, path, where + "." + key));
  }
  return out;
}

using Combination = std::vector<std::pair<std::string, std::string>>;  // (key, value) per axis

// Every combination of the [axes] values, first axis slowest; none without [axes].
std::vector<Combination> axis_combinations(const toml::table& t, const std::string& path) {
  const auto* a = t.get("axes");
  if (!a) return {};
  const auto* tab = a->as_table();
  if (!tab) fail(path, "axes", "must be a table of \"section.key\" = [values]");
  if (tab->empty()) return {};
  std::vector<Combination> combos = {{}};
  for (const auto& [k, v] : *tab) {
    const std::string key(k.str());
    const auto* arr = v.as_array();
    if (!arr || arr->empty()) fail(path, "axes." + key, "must be a non-empty array of values");
    if (key.find('.') == std::string::npos) fail(path, "axes." + key, "keys are \"section.key\"");
    std::vector<Combination> next;
    for (const auto& c : combos)
      for (const auto& n : *arr) {
        auto d = c;
        d.push_back({key, value_text(n, path, "axes." + key)});
        next.push_back(d);
      }
    combos.swap(next);
  }
  return combos;
}

// The runs of a sweep file, engines last; names are unique.
class RowList {
 public:
  RowList(SweepFile& f, std::vector<std::string> engines) : f_(f), engines_(std::move(engines)) {}
  void add(std::string name, const std::vector<std::string>& sets) {
    for (const auto& e : engines_) {
      const std::string n = engines_.size() > 1 ? name + "_" + e : name;
      if (!names_.insert(n).second) fail(f_.path, "row", fmt::format("two runs are named '{}'", n));
      SweepRow row;
      row.name = n, row.engine = e, row.overrides = sets;
      f_.rows.push_back(std::move(row));
    }
  }

 private:
  SweepFile& f_;
  std::vector<std::string> engines_;
  std::set<std::string> names_;
};

void add_axis_rows(const std::vector<Combination>& combos, RowList& rows) {
  for (const auto& c : combos) {
    std::string name;
    std::vector<std::string> sets;
    for (const auto& [k, v] : c) {  // appended, not "_" + part: GCC 12 -Wrestrict false positive (bug 105651)
      if (!name.empty()) name += '_';
      name += name_part(k, v);
      sets.push_back(k + "=" + v);
    }
    rows.add(name, sets);
  }
}

void add_listed_rows(const toml::table& t, const std::string& path, RowList& rows) {
  const auto* listed = t.get("row");
  if (!listed) return;
  const auto* arr = listed->as_array();
  if (!arr) fail(path, "row", "must be an array of tables ([[row]])");
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const auto* r = (*arr)[k].as_table();
    const std::string where = fmt::format("row[{}]", k);
    if (!r) fail(path, where, "must be a table with name and set");
    for (const auto& [rk, rv] : *r)
      if (rk.str() != "name" && rk.str() != "set") fail(path, where + "." + std::string(rk.str()), "unknown key (name, set)");
    const auto name = (*r)["name"].value<std::string>();
    if (!name || name->empty() || name->find('/') != std::string::npos || *name == "piles")
      fail(path, where + ".name", "must be a non-empty name without '/' (and not 'piles')");
    rows.add(*name, read_sets(r->get("set"), path, where + ".set"));
  }
}

// [slurm]: strings checked by study/slurm_settings, integers by their range.
SlurmSettings read_slurm(const toml::node* n, const std::string& path) {
  SlurmSettings s;
  if (!n) return s;
  const auto* t = n->as_table();
  if (!t) fail(path, "slurm", "must be a table ([slurm])");
  auto text = [&](const std::string& key) -> std::string {
    const auto* v = t->get(key);
    if (!v) return "";
    if (!v->is_string()) fail(path, "slurm." + key, "must be a string");
    return v->value<std::string>().value();
  };
  auto where = [&](const std::string& key) { return fmt::format("{}: slurm.{}", path, key); };
  for (const auto& [k, v] : *t) {
    static const std::set<std::string> known = {"time",    "pile_time",  "mem",           "partition",
                                                "account", "directives", "signal_lead_s", "max_requeues"};
    if (!known.count(std::string(k.str())))
      fail(path, "slurm." + std::string(k.str()),
           "unknown key (time, pile_time, mem, partition, account, directives, signal_lead_s, max_requeues)");
  }
  s.time = text("time"), s.pile_time = text("pile_time"), s.mem = text("mem");
  s.partition = text("partition"), s.account = text("account");
  for (const auto& [v, key] : {std::pair{&s.time, "time"}, std::pair{&s.pile_time, "pile_time"}})
    if (!v->empty()) slurm_time_s(*v, where(key));
  if (!s.mem.empty()) check_slurm_mem(s.mem, where("mem"));
  if (!s.partition.empty()) check_slurm_name(s.partition, where("partition"));
  if (!s.account.empty()) check_slurm_name(s.account, where("account"));
  if (const auto* d = t->get("directives")) {
    const auto* arr = d->as_array();
    if (!arr) fail(path, "slurm.directives", "must be an array of strings, e.g. [\"--qos=long\"]");
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const auto v = (*arr)[k].value<std::string>();
      if (!v || !(*arr)[k].is_string()) fail(path, fmt::format("slurm.directives[{}]", k), "must be a string");
      check_slurm_directive(*v, where(fmt::format("directives[{}]", k)));
      s.directives.push_back(*v);
    }
  }
  s.signal_lead_s = int_in(*t, path, "signal_lead_s", 1, 65535, s.signal_lead_s, "slurm.");
  s.max_requeues = int_in(*t, path, "max_requeues", 0, 1000, s.max_requeues, "slurm.");
  return s;
}

// The points and their seeds (the seed each point's scene has); the names replicas take
// (up to the most a point can have) must not be a run's.
void read_points(SweepFile& f) {
  for (auto& r : f.rows) r.point = r.name;
  f.points = f.rows;
  std::set<std::string> names;
  for (const auto& r : f.rows) names.insert(r.name);
  const int most = std::max(f.replicas, f.replicas_max);
  for (const auto& r : f.points) {
    auto ov = f.base;
    ov.insert(ov.end(), r.overrides.begin(), r.overrides.end());
    try {
      f.point_seeds.push_back(read_scene(f.scene_path, ov).seed);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: run '{}': {}", f.path, r.name, e.what()));
    }
    if (f.replicas < 2 && !f.adaptive()) continue;
    for (int k = 0; k < most; ++k)
      if (names.count(fmt::format("{}_r{}", r.name, k)))
        fail(f.path, "replicas", fmt::format("replica '{}_r{}' has the name of a run", r.name, k));
  }
}

// The adaptive keys, checked (nothing runs or is written before): a target in (0, 1], a cap in
// [replicas, kMaxReplicas], a quantity the table pools.
void read_adaptive(SweepFile& f, const toml::table& t, double cli_target, int cli_max) {
  const std::string& path = f.path;
  if (const auto* v = t.get("replicas_target")) {
    const auto d = v->value<double>();
    if (!(v->is_floating_point() || v->is_integer()) || !d || !std::isfinite(*d) || *d <= 0 || *d > 1)
      fail(path, "replicas_target", "must be a number in (0, 1]: the pooled relative error to reach, e.g. 0.01");
    f.replicas_target = *d;
  }
  if (!std::isnan(cli_target)) {
    if (!std::isfinite(cli_target) || cli_target <= 0 || cli_target > 1)
      throw InputError("--replicas-target: must be a number in (0, 1]: the pooled relative error to reach, e.g. 0.01");
    f.replicas_target = cli_target;
  }
  const char* max_what = "must be an integer in [replicas, {}]: the most piles (runs) a point may take";
  if (const auto* v = t.get("replicas_max")) {
    const auto i = v->value<std::int64_t>();
    if (!v->is_integer() || !i || *i < 1 || *i > kMaxReplicas)
      fail(path, "replicas_max", fmt::format(fmt::runtime(max_what), kMaxReplicas));
    f.replicas_max = int(*i);
  }
  if (cli_max != -1) {
    if (cli_max < 1 || cli_max > kMaxReplicas)
      throw InputError(fmt::format("--replicas-max: must be an integer in [1, {}]", kMaxReplicas));
    f.replicas_max = cli_max;
  }
  if (const auto* v = t.get("replicas_quantity")) {
    const auto q = v->value<std::string>();
    const bool known = v->is_string() && std::any_of(std::begin(kReplicaQuantities), std::end(kReplicaQuantities),
                                                     [&](const char* k) { return *q == k; });
    if (!known) fail(path, "replicas_quantity", "must be \"outlet_flow\" or \"key_area_flow\" (the quantities the table pools)");
    f.replicas_quantity = *q;
  }
  const bool has_max = t.contains("replicas_max") || cli_max != -1;
  if (!f.adaptive()) {
    if (has_max) fail(path, "replicas_max", "needs replicas_target (or --replicas-target): the cap of adaptive replicas");
    if (t.contains("replicas_quantity")) fail(path, "replicas_quantity", "needs replicas_target (or --replicas-target)");
    return;
  }
  if (!has_max)
    fail(path, "replicas_max", fmt::format("missing: replicas_target needs a cap, an integer in [replicas = {}, {}]",
                                           f.replicas, kMaxReplicas));
  if (f.replicas_max < f.replicas)
    fail(path, "replicas_max", fmt::format("{} is below replicas = {}: must be an integer in [{}, {}]", f.replicas_max,
                                           f.replicas, f.replicas, kMaxReplicas));
  if (f.replicas_max < kMinReplicasOnTarget)
    fail(path, "replicas_max",
         fmt::format("{} is below {}: a point stops on replicas_target only with at least {} replicas "
                     "(docs/physics.md §6.11), so every point would end at the cap",
                     f.replicas_max, kMinReplicasOnTarget, kMinReplicasOnTarget));
}

// Every run's scene is valid before anything runs (the message names the key).
void check_rows(const SweepFile& f) {
  for (const auto& r : f.rows) {
    auto ov = f.base;
    ov.insert(ov.end(), r.overrides.begin(), r.overrides.end());
    try {
      read_scene(f.scene_path, ov);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: run '{}': {}", f.path, r.name, e.what()));
    }
  }
}

}  // namespace

std::vector<SweepRow> replica_rows(const SweepFile& f, const std::vector<int>& n) {
  if (n.size() != f.points.size()) throw std::logic_error("replica_rows: one count per point");
  if (f.replicas < 2 && !f.adaptive()) return f.points;  // one pile per point: the runs are the points
  std::vector<SweepRow> out;
  for (std::size_t p = 0; p < f.points.size(); ++p)
    for (int k = 0; k < n[p]; ++k) {
      SweepRow c = f.points[p];
      c.name = fmt::format("{}_r{}", c.name, k), c.replica = k;
      c.overrides.push_back(fmt::format("scene.seed={}", replica_seed(f.point_seeds[p], k)));  // last: over the point's
      out.push_back(std::move(c));
    }
  return out;
}

SweepFile read_sweep_file(const std::string& path, const std::vector<std::string>& extra_base, int cli_replicas,
                          double cli_target, int cli_max) {
  namespace fs = std::filesystem;
  const toml::table t = parse_toml(path);
  SweepFile f;
  f.path = path;
  static const std::set<std::string> known = {"scene", "engines", "jobs",           "threads",
                                              "replicas", "replicas_target", "replicas_max", "replicas_quantity",
                                              "set",   "axes",    "row",  "slurm"};
  for (const auto& [k, v] : t)
    if (!known.count(std::string(k.str())))
      fail(path, std::string(k.str()),
           "unknown key (one of scene, engines, jobs, threads, replicas, replicas_target, replicas_max, "
           "replicas_quantity, set, axes, row, slurm)");
  const auto scene = t["scene"].value<std::string>();
  if (!scene) fail(path, "scene", "missing: the base scene file (a string, relative to the sweep file)");
  f.scene_path = (fs::path(path).parent_path() / *scene).lexically_normal().string();
  if (!fs::is_regular_file(f.scene_path)) fail(path, "scene", fmt::format("'{}' is not a file", f.scene_path));
  RowList rows(f, read_engines(t, path));
  f.jobs = int_in(t, path, "jobs", 1, 1024, 0);
  f.threads = int_in(t, path, "threads", 1, 256, 1);
  f.replicas = int_in(t, path, "replicas", 1, kMaxReplicas, 1);
  if (cli_replicas != -1) {
    if (cli_replicas < 1 || cli_replicas > kMaxReplicas)
      throw InputError(fmt::format("--replicas: must be an integer in [1, {}]", kMaxReplicas));
    f.replicas = cli_replicas;
  }
  read_adaptive(f, t, cli_target, cli_max);
  f.slurm = read_slurm(t.get("slurm"), path);
  f.base = read_sets(t.get("set"), path, "set");
  f.base.insert(f.base.end(), extra_base.begin(), extra_base.end());
  f.cli_sets = extra_base;
  add_axis_rows(axis_combinations(t, path), rows);
  add_listed_rows(t, path, rows);
  if (f.rows.empty()) fail(path, "axes", "the sweep has no runs: give [axes] or [[row]]");
  read_points(f);
  f.rows = replica_rows(f, std::vector<int>(f.points.size(), f.replicas));
  check_rows(f);
  return f;
}

}  // namespace hopper
