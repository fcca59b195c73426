#include "io/json_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "core/input_error.hpp"
#include "io/atomic_file.hpp"

namespace hopper {

using nlohmann::json;

json json_number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double number_or_nan(const json& j) { return j.is_number() ? j.get<double>() : NAN; }

json json_numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(json_number(x));
  return a;
}

std::vector<double> numbers_or_nan(const json& j) {
  std::vector<double> v;
  for (const auto& x : j) v.push_back(number_or_nan(x));
  return v;
}

json read_json_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open {}", path, what));
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON ({}): {}", path, what, e.what()));
  }
}

void write_json_file(const std::string& path, const json& j) { write_atomic_text(path, j.dump(1) + "\n"); }

}  // namespace hopper
