// results.json: the typed Results as JSON (schema "hopper-results", version 2) and back.
// Version 1 files (before the observers) are read into the same record: their flow rate,
// bulk packing and series land where version 2 keeps them. Anything else is refused with
// an InputError naming the file and what is wrong.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "results_record.hpp"

namespace hopper {

nlohmann::json to_json(const Results& r);
// `where` names the source in error messages (a path).
Results results_from_json(const nlohmann::json& j, const std::string& where);
// Reads a results file, or DIR/results.json when given a run directory.
Results read_results(const std::string& path);
void write_results(const std::string& path, const Results& r);

nlohmann::json to_json(const Estimate& e);
Estimate estimate_from_json(const nlohmann::json& j);

}  // namespace hopper
