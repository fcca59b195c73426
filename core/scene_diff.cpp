#include "scene_diff.hpp"

#include <fmt/format.h>

#include <map>
#include <sstream>
#include <toml++/toml.h>

#include "scene_params.hpp"
#include "scene_reader.hpp"

namespace hopper {
namespace {

std::string value_text(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) return "\"" + s->get() + "\"";
  if (auto d = n.as_floating_point()) return fmt::format("{}", d->get());  // shortest exact: 0.495, 1010000000
  n.visit([&](const auto& v) { os << v; });
  return os.str();
}

void flatten(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  for (auto&& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table())
      flatten(*sub, key, out);
    else
      out.emplace_back(key, value_text(v));
  }
}

// A parameter's default as canonical_toml would write it.
std::string default_text(const std::string& key) {
  const auto dot = key.find('.');
  const ParamSpec* p = dot == std::string::npos ? nullptr : find_param(key.substr(0, dot), key.substr(dot + 1));
  if (!p) return "";
  switch (p->kind) {
    case ParamKind::boolean: return p->def != 0 ? "true" : "false";
    case ParamKind::integer: return fmt::format("{}", static_cast<long long>(p->def));
    case ParamKind::choice: return fmt::format("\"{}\"", choice_name(*p, static_cast<int>(p->def)));
    case ParamKind::real: return fmt::format("{}", p->def);
  }
  return "";
}

}  // namespace

std::vector<std::pair<std::string, std::string>> flatten_scene(const std::string& resolved_toml) {
  std::vector<std::pair<std::string, std::string>> out;
  if (resolved_toml.empty()) return out;
  try {
    flatten(toml::parse(resolved_toml), "", out);
  } catch (const toml::parse_error& e) {
    out.emplace_back("(scene)", fmt::format("unreadable resolved scene: {}", std::string(e.description())));
  }
  return out;
}

std::vector<SceneDifference> scene_differences(const std::string& toml_a, const std::string& toml_b) {
  std::map<std::string, std::pair<std::string, std::string>> keys;  // sorted, every key of either side
  for (const auto& [k, v] : flatten_scene(toml_a)) keys[k].first = v;
  for (const auto& [k, v] : flatten_scene(toml_b)) keys[k].second = v;
  std::vector<SceneDifference> out;
  for (const auto& [k, v] : keys)
    if (v.first != v.second) out.push_back({k, v.first, v.second});
  return out;
}

std::vector<SceneDifference> scene_differences(const Scene& a, const Scene& b) {
  auto d = scene_differences(canonical_toml(a), canonical_toml(b));
  std::erase_if(d, [](SceneDifference& x) {
    if (x.a.empty()) x.a = default_text(x.key);
    if (x.b.empty()) x.b = default_text(x.key);
    return x.a == x.b;
  });
  return d;
}

std::string changes_text(const std::vector<SceneDifference>& d) {
  std::string out;
  for (const auto& x : d)
    out += fmt::format("{}{}: {} -> {}", out.empty() ? "" : ", ", x.key, x.a.empty() ? "(absent)" : x.a,
                       x.b.empty() ? "(absent)" : x.b);
  return out;
}

}  // namespace hopper
