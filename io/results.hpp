// The JSON results file (schema "hopper-results", version 1): the scene, its hash, the
// engine, version, seed and threads, every derived parameter, the time series and the
// summary with error bars. Written atomically.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "core/scene.hpp"
#include "protocol/run.hpp"

namespace hopper {

inline constexpr int kResultsSchemaVersion = 1;

nlohmann::json results_json(const Scene& s, const RunResult& r, int threads);
void write_results(const std::string& path, const nlohmann::json& j);

}  // namespace hopper
