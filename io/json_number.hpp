// A number for a JSON file: a non-finite one (NaN: not measured, no test) is written as
// null, which every JSON reader takes, rather than left to the writer's handling of NaN.
#pragma once
#include <cmath>
#include <nlohmann/json.hpp>

namespace hopper {

inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace hopper
