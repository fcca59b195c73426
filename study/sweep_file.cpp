#include "study/sweep_file.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "core/input_error.hpp"
#include "core/scene_reader.hpp"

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

}  // namespace

SweepFile read_sweep_file(const std::string& path, const std::vector<std::string>& extra_base) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) throw InputError(path + ": is a directory, not a sweep file");
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    if (!fs::exists(path)) throw InputError(path + ": no such file");
    throw InputError(fmt::format("{}:{}:{}: TOML parse error: {}", path, src.begin.line, src.begin.column,
                                 e.description()));
  }
  SweepFile f;
  f.path = path;
  static const std::set<std::string> known = {"scene", "engines", "jobs", "threads", "set", "axes", "row"};
  for (const auto& [k, v] : t)
    if (!known.count(std::string(k.str())))
      fail(path, std::string(k.str()), "unknown key (one of scene, engines, jobs, threads, set, axes, row)");
  const auto scene = t["scene"].value<std::string>();
  if (!scene) fail(path, "scene", "missing: the base scene file (a string, relative to the sweep file)");
  f.scene_path = (fs::path(path).parent_path() / *scene).lexically_normal().string();
  if (!fs::is_regular_file(f.scene_path)) fail(path, "scene", fmt::format("'{}' is not a file", f.scene_path));

  std::vector<std::string> engines = {"dem"};
  if (auto* e = t["engines"].as_array()) {
    engines.clear();
    for (const auto& n : *e) {
      const auto s = n.value<std::string>();
      if (!s || (*s != "dem" && *s != "box2d")) fail(path, "engines", "each must be \"dem\" or \"box2d\"");
      engines.push_back(*s);
    }
    if (engines.empty()) fail(path, "engines", "must name at least one engine");
  } else if (t.contains("engines")) {
    fail(path, "engines", "must be an array, e.g. [\"dem\", \"box2d\"]");
  }
  auto int_in = [&](const char* key, int lo, int hi, int def) {
    if (!t.contains(key)) return def;
    const auto v = t[key].value<std::int64_t>();
    if (!v || *v < lo || *v > hi || !t[key].is_integer()) fail(path, key, fmt::format("must be an integer in [{}, {}]", lo, hi));
    return int(*v);
  };
  f.jobs = int_in("jobs", 1, 1024, 0);
  f.threads = int_in("threads", 1, 256, 1);

  auto read_sets = [&](const toml::node* n, const std::string& where) {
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
  };
  f.base = read_sets(t.get("set"), "set");
  f.base.insert(f.base.end(), extra_base.begin(), extra_base.end());
  f.cli_sets = extra_base;

  // The product of the axes, first axis slowest; engines last.
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  if (auto* a = t.get("axes")) {
    const auto* tab = a->as_table();
    if (!tab) fail(path, "axes", "must be a table of \"section.key\" = [values]");
    for (const auto& [k, v] : *tab) {
      const std::string key(k.str());
      const auto* arr = v.as_array();
      if (!arr || arr->empty()) fail(path, "axes." + key, "must be a non-empty array of values");
      if (key.find('.') == std::string::npos) fail(path, "axes." + key, "keys are \"section.key\"");
      std::vector<std::string> vals;
      for (const auto& n : *arr) vals.push_back(value_text(n, path, "axes." + key));
      axes.push_back({key, vals});
    }
  }
  std::vector<std::vector<std::pair<std::string, std::string>>> combos = {{}};
  for (const auto& [key, vals] : axes) {
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& c : combos)
      for (const auto& v : vals) {
        auto d = c;
        d.push_back({key, v});
        next.push_back(d);
      }
    combos.swap(next);
  }
  std::set<std::string> names;
  auto add = [&](std::string name, const std::vector<std::string>& sets, const std::string& engine) {
    if (engines.size() > 1) name += "_" + engine;
    if (!names.insert(name).second) fail(path, "row", fmt::format("two runs are named '{}'", name));
    f.rows.push_back({name, engine, sets});
  };
  if (!axes.empty())
    for (const auto& c : combos)
      for (const auto& e : engines) {
        std::string name;
        std::vector<std::string> sets;
        for (const auto& [k, v] : c) name += (name.empty() ? "" : "_") + name_part(k, v), sets.push_back(k + "=" + v);
        add(name, sets, e);
      }
  if (auto* rows = t.get("row")) {
    const auto* arr = rows->as_array();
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
      const auto sets = read_sets(r->get("set"), where + ".set");
      for (const auto& e : engines) add(*name, sets, e);
    }
  }
  if (f.rows.empty()) fail(path, "axes", "the sweep has no runs: give [axes] or [[row]]");
  // Every run's scene is valid before anything runs (the message names the key).
  for (const auto& r : f.rows) {
    auto ov = f.base;
    ov.insert(ov.end(), r.overrides.begin(), r.overrides.end());
    try {
      read_scene(f.scene_path, ov);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: run '{}': {}", path, r.name, e.what()));
    }
  }
  return f;
}

}  // namespace hopper
