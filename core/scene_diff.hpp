// What differs between two resolved scenes, key by key: shared by `hopper compare` (two
// runs' results.json scene.resolved_toml), a run's summary line (its scene file against the
// --set overrides on top) and a documented reduction (the reduced file against the full
// one, core/scene_reader.hpp [reduction]).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "scene.hpp"

namespace hopper {

// The flattened keys of a resolved scene (TOML text): "table.key" -> the value as TOML
// writes it. Unparsable text yields one key, "(scene)", holding the problem.
std::vector<std::pair<std::string, std::string>> flatten_scene(const std::string& resolved_toml);

// One key whose value differs; "" where one side has no such key.
struct SceneDifference {
  std::string key, a, b;
};
// Sorted by key, every key of either side.
std::vector<SceneDifference> scene_differences(const std::string& toml_a, const std::string& toml_b);
// Of two scenes' canonical TOML, a key one side leaves out (at its default, a key added
// after results were committed) shown with that default.
std::vector<SceneDifference> scene_differences(const Scene& a, const Scene& b);

// "hopper.outlet_mm: 30 -> 20, scene.seed: 1 -> 3" ("" when none).
std::string changes_text(const std::vector<SceneDifference>& d);

}  // namespace hopper
