// `hopper movie`, `hopper plot` (the Python tools of scripts/hopperplot/, which check their
// values themselves) and `hopper compare` (compare/).
#include <memory>

#include "app/commands.hpp"
#include "app/python_tool.hpp"
#include "compare/compare_command.hpp"

namespace hopper {
namespace {

// A subcommand drawn by a Python tool: its positional arguments, then the flags given, in
// order (`repeatable`: once per occurrence, for --only).
using Flags = std::initializer_list<std::pair<const char*, const char*>>;
CLI::App* add_tool(CLI::App& app, Commands& out, const char* name, const char* what, const char* module,
                   const char* positional, const char* positional_doc, Flags flags, bool repeatable) {
  struct Args {
    std::vector<std::string> args, flags;
  };
  auto t = std::make_shared<Args>();
  auto* sub = app.add_subcommand(name, what);
  sub->add_option(positional, t->args, positional_doc)->required();
  for (auto [flag, doc] : flags) {
    auto* o = sub->add_option_function<std::string>(
        flag, [t, f = std::string(flag)](const std::string& v) { t->flags.insert(t->flags.end(), {f, v}); }, doc);
    if (repeatable) o->trigger_on_parse();
  }
  out.push_back({sub, [t, module] {
                   auto args = t->args;
                   args.insert(args.end(), t->flags.begin(), t->flags.end());
                   return run_python_tool(module, args);
                 }});
  return sub;
}

}  // namespace

void add_movie(CLI::App& app, Commands& out) {
  auto* movie = add_tool(app, out, "movie", "draw a run (or two side by side) as an MP4/GIF movie of its snapshots",
                         "hopperplot.movie", "runs", "RUN_DIR [RUN_DIR2] written by `hopper run --out`",
                         {{"--out", "movie file, .mp4 or .gif, or .png for one still (default RUN_DIR/movie.mp4)"},
                          {"--color", "species (default), speed or force"},
                          {"--fps", "frames per second, 1 to 120"},
                          {"--dpi", "resolution"},
                          {"--from", "first frame, s since the outlet opened"},
                          {"--to", "last frame"}},
                         false);
  movie->get_option("runs")->expected(1, 2);
}

void add_plot(CLI::App& app, Commands& out) {
  add_tool(app, out, "plot", "draw the figures a run (or a sweep of runs) supports, one PNG each", "hopperplot.plot",
           "results", "results.json files or run directories",
           {{"--out", "output folder (default: the run directory; ./plots for several)"},
            {"--only", "draw only this figure (repeatable; NAME.png stem)"},
            {"--dpi", "resolution"},
            {"--force-levels", "force contours, m_S g* (default 10,35,50)"},
            {"--speed-levels", "speed contours, m/s (default 0.015,0.06)"},
            {"--map-top-mm", "top of the maps, mm (default Hb + 1.2 W)"}},
           true);  // --only repeats
}

void add_compare(CLI::App& app, Commands& out) {
  auto cmp = std::make_shared<CompareRequest>();
  auto* compare = app.add_subcommand("compare", "compare two runs (or two sweeps): every shared metric against tolerances");
  compare->add_option("a", cmp->a, "results.json, a run directory or a sweep directory (table.json)")->required();
  compare->add_option("b", cmp->b, "the same for the other side")->required();
  compare->add_option("--tolerances", cmp->tolerances,
                      "tolerance set: a TOML file or a set name (`hopper paths`; default by engines and scene hash)");
  compare->add_option("--report", cmp->report_dir, "write REPORT.md, plots and verdict.json into this folder");
  compare->footer(
      "Default tolerances: a golden side's own tolerances.toml (beside its results.json), else\n"
      "data/tolerances/regression.toml (same engine and scene sha256), dem_vs_box2d.toml (engines\n"
      "differ) or timestep.toml. Exit: 0 PASS, 1 FAIL (a metric out of tolerance), 2 bad input,\n"
      "3 NOTHING JUDGED (no rule of the set applies to any metric: the set does not fit these runs).");
  out.push_back({compare, [cmp] {
                   return run_compare(*cmp, [](const std::string& plan) {
                     return run_python_tool("hopperplot.compare_plots", {plan});
                   });
                 }});
}

}  // namespace hopper
