#include "compare/provenance_diff.hpp"

#include <fmt/format.h>

#include "core/scene_diff.hpp"

namespace hopper {

std::vector<std::string> provenance_differences(const Results& a, const Results& b) {
  std::vector<std::string> lines;
  for (const auto& d : scene_differences(a.scene.resolved_toml, b.scene.resolved_toml))
    lines.push_back(fmt::format("{}: {} vs {}", d.key, d.a.empty() ? "(absent)" : d.a, d.b.empty() ? "(absent)" : d.b));
  auto line = [&](const char* what, const std::string& va, const std::string& vb) {
    if (va != vb) lines.push_back(fmt::format("{}: {} vs {}", what, va, vb));
  };
  line("engine", a.engine, b.engine);
  line("seed", std::to_string(a.seed), std::to_string(b.seed));
  line("threads", std::to_string(a.threads), std::to_string(b.threads));
  line("build", a.build, b.build);
  return lines;
}

}  // namespace hopper
