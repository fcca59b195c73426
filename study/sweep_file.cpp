#include "study/sweep_file.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "core/input_error.hpp"
#include "core/scene_reader.hpp"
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

// N >= 2 replicas: each row becomes N runs of the point, replica r with its own seed
// (study/replica_seeds.hpp), derived from the seed the point's scene has.
void expand_replicas(SweepFile& f) {
  for (auto& r : f.rows) r.point = r.name;
  if (f.replicas < 2) return;
  std::vector<SweepRow> out;
  std::set<std::string> names;
  for (const auto& r : f.rows) names.insert(r.name);
  for (const auto& r : f.rows) {
    auto ov = f.base;
    ov.insert(ov.end(), r.overrides.begin(), r.overrides.end());
    std::uint64_t seed = 0;
    try {
      seed = read_scene(f.scene_path, ov).seed;
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: run '{}': {}", f.path, r.name, e.what()));
    }
    for (int k = 0; k < f.replicas; ++k) {
      SweepRow c = r;
      c.name = fmt::format("{}_r{}", r.name, k), c.replica = k;
      if (names.count(c.name)) fail(f.path, "replicas", fmt::format("replica '{}' has the name of a run", c.name));
      c.overrides.push_back(fmt::format("scene.seed={}", replica_seed(seed, k)));  // last: over the point's
      out.push_back(std::move(c));
    }
  }
  f.rows.swap(out);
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

SweepFile read_sweep_file(const std::string& path, const std::vector<std::string>& extra_base, int cli_replicas) {
  namespace fs = std::filesystem;
  const toml::table t = parse_toml(path);
  SweepFile f;
  f.path = path;
  static const std::set<std::string> known = {"scene", "engines", "jobs", "threads", "replicas",
                                              "set",   "axes",    "row",  "slurm"};
  for (const auto& [k, v] : t)
    if (!known.count(std::string(k.str())))
      fail(path, std::string(k.str()),
           "unknown key (one of scene, engines, jobs, threads, replicas, set, axes, row, slurm)");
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
  f.slurm = read_slurm(t.get("slurm"), path);
  f.base = read_sets(t.get("set"), path, "set");
  f.base.insert(f.base.end(), extra_base.begin(), extra_base.end());
  f.cli_sets = extra_base;
  add_axis_rows(axis_combinations(t, path), rows);
  add_listed_rows(t, path, rows);
  if (f.rows.empty()) fail(path, "axes", "the sweep has no runs: give [axes] or [[row]]");
  expand_replicas(f);
  check_rows(f);
  return f;
}

}  // namespace hopper
