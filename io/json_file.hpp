// JSON files of the project, read and written one way: NaN is not JSON, so numbers are
// written through json_number (NaN and infinities as null) and read back through
// number_or_nan (null as NaN); files are written atomically (dump(1) and a newline) and a
// file that cannot be opened or parsed is an InputError naming it.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hopper {

nlohmann::json json_number(double v);                  // null when not finite
double number_or_nan(const nlohmann::json& j);         // NaN unless a number
nlohmann::json json_numbers(const std::vector<double>& v);
std::vector<double> numbers_or_nan(const nlohmann::json& j);

// `what` names the file's kind in the message ("the sweep table").
nlohmann::json read_json_file(const std::string& path, const std::string& what);
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace hopper
