// What a comparison says, three ways: a terminal table (metric, A, B, A - B with its
// error, the test, the verdict and why), REPORT.md (the same table, the provenance and the
// overlay plots) and verdict.json (every metric's numbers and verdict, the overall pass),
// the last two in a report directory, written atomically.
//
// The plots are drawn by scripts/hopperplot/compare_plots.py from a plan
// (compare_plots.json in the report directory: what to draw and which PNG to write). The
// Python process is started by the caller through `PlotRunner` — in `hopper` that is
// app/python_tool.hpp's run_python_tool, which lives in the app layer (it spawns a process
// and knows the source tree's scripts/): compare/ stays a library of pure comparisons and
// file writers, and the tests can pass a runner that draws nothing.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "compare/metrics.hpp"
#include "compare/tolerances.hpp"
#include "io/verdict_io.hpp"

namespace hopper {

// Draws the plan at `plan_path`; returns the tool's exit code (0: every PNG written).
using PlotRunner = std::function<int(const std::string& plan_path)>;

// The comparison's verdict: FAIL when a metric fails; NOTHING JUDGED when none passed or
// failed (no rule applied: a wrong tolerance set reads as agreement otherwise); else PASS.
enum class Overall { pass, fail, nothing_judged };
Overall overall_verdict(const Comparison& c);
const char* overall_name(Overall o);  // "PASS", "FAIL", "NOTHING JUDGED"
int overall_exit_code(Overall o);     // 0, 1, 3 (2 is bad input)
bool overall_pass(const Comparison& c);  // overall_verdict == pass
// At most 120 columns: metric, A, B, A - B, verdict (why); settings listed apart below it,
// then the summary line. The tests and full reasons are in the report.
constexpr std::size_t kTerminalWidth = 120;
std::string terminal_table(const Comparison& c);
VerdictFile verdict_record(const Comparison& c, const ToleranceSet& set);  // verdict.json (io/verdict_io.hpp)
// `pngs_drawn`: whether the plot tool succeeded (the report then links the PNGs).
std::string markdown_report(const Comparison& c, const ToleranceSet& set, const nlohmann::json& plan,
                            bool pngs_drawn);
// The plot plan; writes the field maps it names (FIELD.bin: float64 arrays A, B, A - B,
// each ny * nx row-major, iy = 0 at the bottom) into `dir`.
nlohmann::json write_plot_plan(const Comparison& c, const std::string& dir);

// Makes `dir` (InputError when it cannot be a folder), writes the plan and the field maps,
// runs `plots` (a null runner draws nothing), then REPORT.md and verdict.json.
void write_report(const Comparison& c, const ToleranceSet& set, const std::string& dir, const PlotRunner& plots);

}  // namespace hopper
