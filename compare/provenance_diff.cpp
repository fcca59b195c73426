#include "compare/provenance_diff.hpp"

#include <fmt/format.h>

#include <map>
#include <sstream>
#include <toml++/toml.h>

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

std::string threads_text(const Results& r) {
  return r.threads_used == r.threads ? std::to_string(r.threads) : fmt::format("{} ({} used)", r.threads, r.threads_used);
}

std::vector<std::string> provenance_differences(const Results& a, const Results& b) {
  std::vector<std::string> lines;
  std::map<std::string, std::pair<std::string, std::string>> keys;  // sorted, every key of either side
  for (const auto& [k, v] : flatten_scene(a.scene.resolved_toml)) keys[k].first = v;
  for (const auto& [k, v] : flatten_scene(b.scene.resolved_toml)) keys[k].second = v;
  for (const auto& [k, v] : keys)
    if (v.first != v.second)
      lines.push_back(fmt::format("{}: {} vs {}", k, v.first.empty() ? "(absent)" : v.first,
                                  v.second.empty() ? "(absent)" : v.second));
  auto line = [&](const char* what, const std::string& va, const std::string& vb) {
    if (va != vb) lines.push_back(fmt::format("{}: {} vs {}", what, va, vb));
  };
  line("engine", a.engine, b.engine);
  if (!keys.count("seed")) line("seed", std::to_string(a.seed), std::to_string(b.seed));  // else listed above
  line("threads", threads_text(a), threads_text(b));
  line("build", a.build, b.build);
  return lines;
}

}  // namespace hopper
