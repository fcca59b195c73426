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

namespace {

// A golden: a run directory (or its results.json) with tolerances.toml beside results.json
// (data/golden/two_grains/). Its own set says what another run must reproduce.
std::string golden_tolerances(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p(path);
  const std::filesystem::path dir = std::filesystem::is_directory(p, ec) ? p : p.parent_path();
  const std::filesystem::path tol = dir / "tolerances.toml";
  if (std::filesystem::exists(dir / "results.json", ec) && std::filesystem::is_regular_file(tol, ec))
    return tol.string();
  return "";
}

}  // namespace

int run_compare(const CompareRequest& req, const PlotRunner& plots) {
  Comparison c = compare_paths(req.a, req.b);
  ToleranceSet set;
  std::string why;
  if (!req.tolerances.empty()) {
    set = read_tolerances(tolerance_path(req.tolerances));
    why = "given by --tolerances";
  } else if (const std::string ga = golden_tolerances(req.a), gb = golden_tolerances(req.b); !ga.empty() || !gb.empty()) {
    // The golden's own set before any default: a --set changes the scene hash, and the
    // provenance default would pick a set that knows nothing of the golden's metrics.
    const bool from_a = !ga.empty();
    set = read_tolerances(from_a ? ga : gb);
    set.source = display_path(from_a ? ga : gb);
    why = fmt::format("{} is a golden: its own tolerances.toml", from_a ? "A" : "B");
  } else {
    const std::string name = default_tolerance_set(c);
    set = read_tolerances(tolerance_file(name));
    set.source = display_path(tolerance_file(name));
    why = fmt::format("default: {}", name == "regression"     ? "same engine and scene sha256"
                                     : name == "dem_vs_box2d" ? "the engines differ"
                                                              : "same engine, scenes differ");
  }
  fmt::print("tolerances: {} ({})\n", set.source, why);
  // What differs between the runs, before any verdict (the report lists every line).
  constexpr std::size_t kShown = 20;
  if (c.differences.empty()) fmt::print("differs: nothing (resolved scenes, engines, seeds, threads, builds equal)\n");
  for (std::size_t i = 0; i < c.differences.size() && i < kShown; ++i) {
    std::string line = "differs: " + c.differences[i];
    if (line.size() > kTerminalWidth) line = line.substr(0, kTerminalWidth - 3) + "...";
    fmt::print("{}\n", line);
  }
  if (c.differences.size() > kShown)
    fmt::print("differs: ... and {} more (see the report)\n", c.differences.size() - kShown);
  apply_tolerances(c.metrics, set);
  fmt::print("{}", terminal_table(c));
  if (!req.report_dir.empty()) {
    std::fflush(stdout);  // the plot tool writes to the same terminal
    write_report(c, set, req.report_dir, plots);
    fmt::print("report: {}/REPORT.md, {}/verdict.json\n", req.report_dir, req.report_dir);
  }
  return overall_exit_code(overall_verdict(c));
}

}  // namespace hopper
