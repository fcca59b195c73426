#include "compare/provenance_diff.hpp"

#include <fmt/format.h>

#include "core/scene_diff.hpp"

namespace hopper {

std::string threads_text(const Results& r) {
  return r.threads_used == r.threads ? std::to_string(r.threads) : fmt::format("{} ({} used)", r.threads, r.threads_used);
}

std::vector<std::string> provenance_differences(const Results& a, const Results& b) {
  std::vector<std::string> lines;
  bool scene_has_seed = false;  // then a differing seed is a scene key, listed with the others
  for (const auto& [key, value] : flatten_scene(a.scene.resolved_toml)) scene_has_seed |= key == "scene.seed";
  for (const auto& d : scene_differences(a.scene.resolved_toml, b.scene.resolved_toml))
    lines.push_back(fmt::format("{}: {} vs {}", d.key, d.a.empty() ? "(absent)" : d.a, d.b.empty() ? "(absent)" : d.b));
  auto line = [&](const char* what, const std::string& va, const std::string& vb) {
    if (va != vb) lines.push_back(fmt::format("{}: {} vs {}", what, va, vb));
  };
  line("engine", a.engine, b.engine);
  if (!scene_has_seed) line("seed", std::to_string(a.seed), std::to_string(b.seed));  // else listed above
  line("threads", threads_text(a), threads_text(b));
  line("build", a.build, b.build);
  return lines;
}

}  // namespace hopper
