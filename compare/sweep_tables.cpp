#include "compare/sweep_tables.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "core/input_error.hpp"
#include "io/results_json.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
}

// A path from table.json: relative to the sweep directory when it exists there.
fs::path resolve(const fs::path& sweep, const std::string& p) {
  const fs::path given(p);
  if (given.is_absolute()) return given;
  if (fs::exists(sweep / given)) return sweep / given;
  return given;
}

struct Row {
  std::string name;
  fs::path results;
};

std::vector<Row> read_table(const fs::path& sweep) {
  const fs::path file = sweep / "table.json";
  const json t = read_json(file);
  if (!t.is_array()) throw InputError(fmt::format("{}: expected an array of rows {{name, dir, results}}", file.string()));
  std::vector<Row> rows;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const json& r = t[i];
    if (!r.is_object() || !r.contains("name") || !r["name"].is_string())
      throw InputError(fmt::format("{}: row {}: needs a string \"name\"", file.string(), i));
    Row row{r["name"].get<std::string>(), {}};
    if (r.contains("results") && r["results"].is_string()) {
      row.results = resolve(sweep, r["results"].get<std::string>());
    } else if (r.contains("dir") && r["dir"].is_string()) {
      row.results = resolve(sweep, r["dir"].get<std::string>()) / "results.json";
    } else {
      throw InputError(fmt::format("{}: row {} ({}): needs \"results\" or \"dir\" (strings)", file.string(), i,
                                   row.name));
    }
    rows.push_back(row);
  }
  return rows;
}

struct FitValue {
  double value = NAN, stderr_ = NAN;
};

std::map<std::string, FitValue> read_beverloo(const fs::path& file) {
  const json j = read_json(file);
  std::map<std::string, FitValue> out;
  for (const char* k : {"C", "k"}) {
    if (!j.contains(k) || !j[k].is_object() || !j[k].contains("value") || !j[k]["value"].is_number() ||
        !j[k].contains("stderr") || !j[k]["stderr"].is_number())
      throw InputError(fmt::format("{}: {}: expected {{\"value\": number, \"stderr\": number}}", file.string(), k));
    out[k] = {j[k]["value"].get<double>(), j[k]["stderr"].get<double>()};
  }
  return out;
}

}  // namespace

bool is_sweep_dir(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_regular_file(fs::path(path) / "table.json", ec);
}

void compare_sweeps(const std::string& dir_a, const std::string& dir_b, Comparison& out) {
  const auto rows_a = read_table(dir_a), rows_b = read_table(dir_b);
  std::map<std::string, fs::path> by_name_b;
  for (const auto& r : rows_b) by_name_b[r.name] = r.results;
  std::map<std::string, bool> in_a;
  for (const auto& ra : rows_a) {
    in_a[ra.name] = true;
    const auto it = by_name_b.find(ra.name);
    if (it == by_name_b.end()) {
      out.notes.push_back(fmt::format("row {}: in A ({}) only", ra.name, dir_a));
      continue;
    }
    RunData a{read_results(ra.results.string()), ra.results.parent_path()};
    RunData b{read_results(it->second.string()), it->second.parent_path()};
    if (out.engine_a.empty()) out.engine_a = a.results.engine, out.engine_b = b.results.engine;
    compare_runs(a, b, ra.name, out);
  }
  for (const auto& rb : rows_b)
    if (!in_a.contains(rb.name)) out.notes.push_back(fmt::format("row {}: in B ({}) only", rb.name, dir_b));

  const fs::path ba = fs::path(dir_a) / "beverloo.json", bb = fs::path(dir_b) / "beverloo.json";
  if (fs::exists(ba) && fs::exists(bb)) {
    const auto fa = read_beverloo(ba), fb = read_beverloo(bb);
    for (const char* k : {"C", "k"}) {
      Estimate ea, eb;  // blocks 0: the normal limit
      ea.mean = fa.at(k).value, ea.stderr_ = fa.at(k).stderr_;
      eb.mean = fb.at(k).value, eb.stderr_ = fb.at(k).stderr_;
      ea.unit = eb.unit = std::string(k) == "C" ? "-" : "d";
      out.metrics.push_back(compare_estimate(std::string("beverloo.") + k, ea, eb));
    }
  } else if (fs::exists(ba) != fs::exists(bb)) {
    out.notes.push_back(fmt::format("beverloo.json in {} only: C and k not compared", fs::exists(ba) ? dir_a : dir_b));
  }
}

}  // namespace hopper
