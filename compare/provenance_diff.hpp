// What differs between two runs' provenance, one line per difference, shown before the
// verdict so a reader sees at once why two results may differ: every key of the resolved
// scenes (results.json scene.resolved_toml, flattened to "table.key" by core/scene_diff) whose value differs
// ("material.friction: 0.5 vs 0.495"; "(absent)" where one side has no such key), then the
// engine, seed, thread count and build when they differ. Equal provenance gives no lines.
#pragma once
#include <string>
#include <vector>

#include "io/results_record.hpp"

namespace hopper {

std::vector<std::string> provenance_differences(const Results& a, const Results& b);

// "2", or "2 (1 used)" when the engine stepped on fewer threads than asked (small scenes).
std::string threads_text(const Results& r);

}  // namespace hopper
