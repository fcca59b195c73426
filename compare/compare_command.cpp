#include "compare/compare_command.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "core/resources.hpp"
#include "version.hpp"

namespace hopper {
namespace {

// A path inside the source tree shown relative to it (reports are committed).
std::string display_path(const std::string& path) {
  std::error_code ec;
  const auto rel = std::filesystem::relative(path, kSourceDir, ec);
  if (ec || rel.empty() || rel.native().starts_with("..")) return path;
  return rel.string();
}

}  // namespace

std::string tolerance_file(const std::string& set_name) {
  return (data_dir().tolerances / (set_name + ".toml")).string();
}

std::string tolerance_path(const std::string& arg) {
  std::error_code ec;
  const bool bare = arg.find('/') == std::string::npos && !arg.ends_with(".toml");
  return bare && !std::filesystem::exists(arg, ec) ? tolerance_file(arg) : arg;
}

int run_compare(const CompareRequest& req, const PlotRunner& plots) {
  Comparison c = compare_paths(req.a, req.b);
  ToleranceSet set;
  if (req.tolerances.empty()) {
    const std::string name = default_tolerance_set(c);
    set = read_tolerances(tolerance_file(name));
    set.source = display_path(tolerance_file(name));
    const char* why = name == "regression"     ? "same engine and scene sha256"
                      : name == "dem_vs_box2d" ? "the engines differ"
                                               : "same engine, scenes differ";
    fmt::print("tolerances: {} (default: {})\n", set.source, why);
  } else {
    set = read_tolerances(tolerance_path(req.tolerances));
    fmt::print("tolerances: {}\n", set.source);
  }
  apply_tolerances(c.metrics, set);
  fmt::print("{}", terminal_table(c));
  if (!req.report_dir.empty()) {
    std::fflush(stdout);  // the plot tool writes to the same terminal
    write_report(c, set, req.report_dir, plots);
    fmt::print("report: {}/REPORT.md, {}/verdict.json\n", req.report_dir, req.report_dir);
  }
  return overall_pass(c) ? 0 : 1;
}

}  // namespace hopper
