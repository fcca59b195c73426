// The `hopper` command: run, fill, check a scene; print the parameter table.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "app/cli_errors.hpp"
#include "app/cmd_sweep.hpp"
#include "app/input_checks.hpp"
#include "app/python_tool.hpp"
#include "compare/compare_command.hpp"
#include "core/material.hpp"
#include "core/scene_params.hpp"
#include "core/scene_reader.hpp"
#include "io/results_json.hpp"
#include "run/derived.hpp"
#include "run/engines.hpp"
#include "study/clog_study.hpp"
#include "interop/lammps_export.hpp"
#include "interop/replay.hpp"
#include "run/run.hpp"
#include "study/tradeoff.hpp"
#include "version.hpp"

using namespace hopper;

namespace {

struct Common {
  std::string scene_path, out, pile, engine = "dem";
  std::vector<std::string> sets;
  std::optional<std::int64_t> seed;  // unset: the scene's own scene.seed
  int threads = 1;
  bool quiet = false, resume = false, no_snapshot_row = false, recompute = false, pile_any_fill = false,
       no_snapshots = false;
  std::vector<double> dt_fractions;
};

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

std::vector<std::string> overrides(const Common& c) {
  auto ov = c.sets;
  if (c.seed) ov.push_back(fmt::format("scene.seed={}", *c.seed));
  return ov;
}

Scene load(const Common& c) { return read_scene(c.scene_path, overrides(c)); }

// An input file named on the command line must be readable before any work starts.
// `what` opens the message: "--pile" for "--pile X: no such file", "--resume:" for a file
// the option implies ("--resume: OUT/checkpoint.bin: no checkpoint to resume from").
void require_readable(const std::string& option, const std::string& path, std::string_view noun,
                      std::string_view missing = "no such file") {
  auto why = unreadable_reason(path, noun);
  if (why == "no such file") why = missing;
  if (!why.empty()) throw SceneError(fmt::format("{} {}: {}", option, path, why));
}

int cmd_check(const Common& c) {
  const Scene s = load(c);
  const auto st = stability(s);
  fmt::print("{}: valid ({} scene)\n", s.source, s.kind == SceneKind::hopper ? "hopper" : "free");
  for (const auto& d : derived_quantities(s))
    fmt::print("  {:<28} {:>14.6g} {:<6} {}\n", d.name, d.value, d.unit, d.doc);
  fmt::print("  stability limit set by {}\n", st.limiting);
  if (!st.ok) {
    fmt::print(stderr, "{}\n", st.message);
    return s.time.allow_unstable ? 0 : 2;
  }
  return 0;
}

int cmd_run(const Common& c, bool fill_only) {
  const Scene s = load(c);
  require_stable(s);
  if (fill_only && s.kind != SceneKind::hopper) throw SceneError(s.source + ": scene.kind: fill needs a hopper scene");
  if (!c.pile.empty() && s.kind != SceneKind::hopper)
    throw SceneError("--pile: a free scene starts from its grains ([[grain]] or scene.grains_csv), not from a pile");
  if (!c.pile.empty()) require_readable("--pile", c.pile, "pile file");
  const std::string out = c.out.empty() ? "out/" + std::filesystem::path(s.source).stem().string() : c.out;
  if (c.resume) require_readable("--resume:", out + "/checkpoint.bin", "checkpoint", "no checkpoint to resume from");
  auto sim = make_engine(s, c.engine, c.threads);
  const OutputFolder folder(out);  // last: every refusal above leaves no folder behind
  RunOptions opt;
  opt.out_dir = out;
  opt.threads = c.threads;
  opt.pile_in = c.pile;
  opt.fill_only = fill_only;
  opt.progress = !c.quiet;
  opt.resume = c.resume;
  opt.pile_any_fill = c.pile_any_fill;
  opt.write_snapshots = !c.no_snapshots;
  opt.stop = &g_stop;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const Results r = run_scene(s, *sim, opt).results;
  write_results(out + (fill_only ? "/fill.json" : "/results.json"), r);
  std::filesystem::remove(out + "/checkpoint.bin");  // the run is complete
  const Estimate& f = r.outlet_flow();
  if (fill_only) {
    fmt::print("{}: {} grains, pile written to {}/pile.bin (bulk packing {:.4f})\n", s.source, r.grains, out,
               r.bulk_packing());
  } else if (s.kind == SceneKind::hopper) {
    const std::string flow = r.value("outlet_flow", "clogged") > 0
                                 ? std::string("CLOGGED (no grain left in the measured time)")
                                 : fmt::format("outlet flow rate {:.2f} +- {:.2f} m_S/s ({})", f.mean, f.stderr_,
                                               f.steady ? "steady" : "NOT steady");
    fmt::print("{}: {} grains, {}, bulk packing {:.4f}, {:.3g} particle-steps/s; results in {}/results.json\n",
               s.source, r.grains, flow, r.bulk_packing(), r.timing.particle_steps_per_s, out);
  } else {
    fmt::print("{}: {} grains, {} steps, {:.3g} particle-steps/s; results in {}/results.json\n", s.source, r.grains,
               r.timing.steps, r.timing.particle_steps_per_s, out);
  }
  return 0;
}

int cmd_tradeoff(const Common& c) {
  const auto ov = overrides(c);
  const Scene s = read_scene(c.scene_path, ov);  // validate before hours of work
  if (!c.pile.empty()) require_readable("--pile", c.pile, "pile file");
  const std::string out = c.out.empty() ? "out/tradeoff_" + std::filesystem::path(s.source).stem().string() : c.out;
  if (c.recompute) require_readable("--recompute:", out + "/tradeoff.json", "trade study", "no trade study to recompute");
  const OutputFolder folder(out);
  LadderOptions lo;
  if (!c.dt_fractions.empty()) lo.dt_fractions = c.dt_fractions;
  lo.snapshot_row = !c.no_snapshot_row;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto rows = c.recompute ? recompute_tradeoff(c.scene_path, ov, out)
                                : run_tradeoff(c.scene_path, ov, default_ladder(c.scene_path, ov, lo), out,
                                               c.threads, !c.quiet, c.pile, &g_stop);
  write_tradeoff(out, rows);
  fmt::print("{}", tradeoff_markdown(rows));
  fmt::print("written: {}/tradeoff.{{md,csv,json}}; plot: /usr/bin/python3 scripts/plot_tradeoff.py {}\n", out, out);
  return 0;
}

// `hopper export lammps`: the settled pile (--pile, or our fill) and the opened run as a
// LAMMPS deck (interop/lammps_export.hpp, docs/lammps.md).
int cmd_export_lammps(const Common& c) {
  const Scene s = load(c);
  require_stable(s);
  require_lammps_translatable(s, "export lammps");
  if (!c.pile.empty()) require_readable("--pile", c.pile, "pile file");
  if (c.out.empty()) throw SceneError("export lammps: --out DIR is required");
  const OutputFolder folder(c.out);
  const auto pile = settled_pile_grains(s, c.engine, c.pile, c.out, !c.quiet);
  const auto plan = write_lammps_hopper_run(s, pile, c.out, c.pile);
  fmt::print("{}: {} grains; wrote {}/in.hopper and data.hopper ({} steps, a dump every {} into {}/dump/); run: "
             "(cd {} && lmp -in in.hopper)\n",
             s.source, pile.size(), c.out, plan.steps, plan.dump_every, c.out, c.out);
  return 0;
}

// `hopper import lammps`: a LAMMPS dump sequence measured by our observers (interop/replay.hpp).
int cmd_import_lammps(const Common& c, const std::string& dump_dir) {
  const Scene s = load(c);
  if (c.out.empty()) throw SceneError("import lammps: --out RUN_DIR is required");
  ReplayInfo info = lammps_replay_info(dump_dir);
  info.pile_from = dump_dir;
  if (!std::filesystem::is_directory(dump_dir))
    throw SceneError(fmt::format("import lammps: {}: not a folder of LAMMPS dumps", dump_dir));
  const OutputFolder folder(c.out);  // fields.bin is written beside results.json
  Results r = replay_dumps(s, dump_dir, info, c.out);  // reads and checks every dump before writing
  write_results(c.out + "/results.json", r);
  const Estimate& f = r.outlet_flow();
  fmt::print("{}: {} grains, {} ({}), outlet flow rate {:.2f} +- {:.2f} m_S/s ({}), {} recycled; results in "
             "{}/results.json\n",
             dump_dir, r.grains, r.version, r.engine, f.mean, f.stderr_, f.steady ? "steady" : "NOT steady",
             r.timing.recycled, c.out);
  return 0;
}

int cmd_params(bool markdown) {
  std::string_view section;
  if (markdown) fmt::print("# Scene parameters\n\nGenerated by `hopper params --markdown` from the one defaults "
                           "table (core/scene_params.cpp).\nKeys carry their unit; ranges are closed.\n");
  for (const auto& p : scene_params()) {
    if (p.section != section) {
      section = p.section;
      if (markdown) fmt::print("\n## [{}]\n\n| key | default | range | meaning |\n| --- | --- | --- | --- |\n", section);
    }
    std::string def = fmt::format("{:g}", p.def), range = fmt::format("[{:g}, {:g}]", p.lo, p.hi);
    if (p.kind == ParamKind::boolean) def = p.def != 0 ? "true" : "false", range = "true, false";
    if (p.kind == ParamKind::choice) {
      std::string_view rest = p.choices;
      for (int i = 0; i < int(p.def); ++i) rest = rest.substr(rest.find('|') + 1);
      def = fmt::format("\"{}\"", rest.substr(0, rest.find('|')));
      range = std::string(p.choices);
    }
    if (markdown)
      fmt::print("| `{}` | {} | {} | {} |\n", p.key, def, range, p.doc);
    else
      fmt::print("{}.{} = {}  {}  {}\n", p.section, p.key, def, range, p.doc);
  }
  if (markdown)
    fmt::print("\n## Lists\n\n- `[[wall]]`: `x0_mm`, `y0_mm`, `x1_mm`, `y1_mm` (a segment).\n"
               "- `[[grain]]`: `x_mm`, `y_mm`, `diameter_mm`, optional `vx_m_s`, `vy_m_s`, `omega_rad_s` "
               "(free scenes).\n- `scene.grains_csv`: a CSV with header "
               "`x_mm,y_mm,vx_m_s,vy_m_s,omega_rad_s,diameter_mm`.\n"
               "- `extends = \"other.toml\"` at the top: start from another scene file.\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hopper: DEM of bidisperse granular flow through a 2D hopper"};
  app.set_version_flag("--version", fmt::format("hopper {} ({})", kVersion, kGitDescribe));
  app.require_subcommand(1);
  Common c;
  // --seed takes scene.seed's range, so the command line and the scene file agree.
  const ParamSpec& seed = *find_param("scene", "seed");
  auto add_common = [&](CLI::App* sub, bool runs) {
    sub->add_option("scene", c.scene_path, "the scene file (TOML) to " + sub->get_name())->required();
    sub->add_option("--set", c.sets, "override a parameter: section.key=value (repeatable)");
    sub->add_option_function<std::int64_t>(
           "--seed", [&](const std::int64_t& v) { c.seed = v; }, "random seed (overrides scene.seed)")
        ->check(cli::integer_in(std::int64_t(seed.lo), std::int64_t(seed.hi)));
    if (runs) {
      sub->add_option("--out", c.out, "output folder (default out/<scene name>)");
      sub->add_option("--threads", c.threads, "OpenMP threads (results are identical for any count)")
          ->check(cli::integer_in(1, 256));
      sub->add_option("--engine", c.engine, "dem (default) or box2d")->check(cli::one_of({"dem", "box2d"}));
      sub->add_flag("--quiet", c.quiet, "no progress output");
    }
  };
  auto* run = app.add_subcommand("run", "run a scene: fill (or --pile), open the outlet, measure");
  add_common(run, true);
  run->add_option("--pile", c.pile, "start from a settled pile written by `hopper fill` or an earlier run");
  run->add_flag("--resume", c.resume, "continue an interrupted run from OUT/checkpoint.bin (bit-identical)");
  run->add_flag("--pile-any-fill", c.pile_any_fill, "accept a --pile of another time step or material (trade studies)");
  run->add_flag("--no-snapshots", c.no_snapshots, "write no snapshot files");
  // `hopper clog`: an ordinary run that unclogs (remove_arch unless --set says otherwise)
  // and stops after N completed avalanches; run.duration_s (default 10^4 s here) is the cap.
  std::int64_t avalanches = 0;
  auto* clog = app.add_subcommand("clog", "run until N avalanches completed, removing each clogging arch");
  add_common(clog, true);
  clog->add_option("--avalanches", avalanches, "completed avalanches to measure")->required()->check(cli::integer_in(1, 1000000000));
  clog->add_option("--pile", c.pile, "start from a settled pile");
  clog->add_flag("--resume", c.resume, "continue an interrupted run from OUT/checkpoint.bin (bit-identical)");
  ClogStudy study;
  auto* cstudy = app.add_subcommand("clog-study", "clogging over D/d, X_B and engines (a resumable sweep of `clog` runs)");
  add_common(cstudy, true);
  cstudy->add_option("--avalanches", study.avalanches, "completed avalanches per run")->check(cli::integer_in(2, 1000000));
  cstudy->add_option("--cap-s", study.cap_s, "simulated seconds per run at most")->check(cli::positive_number());
  cstudy->add_option("--ratios", study.ratios, "outlet sizes D/d (d: mass-mean diameter)")->check(cli::positive_number());
  cstudy->add_option("--mixtures", study.mixtures, "big-grain mass fractions X_B");
  cstudy->add_option("--engines", study.engines, "dem and/or box2d");
  int cstudy_jobs = 1;
  cstudy->add_option("--jobs", cstudy_jobs, "runs at once (processes, one thread each by default)")
      ->check(cli::integer_in(1, 1024));
  auto* fill = app.add_subcommand("fill", "pour and settle; write the pile that runs with any outlet start from");
  add_common(fill, true);
  auto* check = app.add_subcommand("check", "validate a scene and print its derived quantities");
  add_common(check, false);
  auto* trade = app.add_subcommand("tradeoff", "run the scene at a ladder of cheaper settings: cost vs error, Pareto front");
  add_common(trade, true);
  // The study runs the DEM ladder and a Box2D row itself: an --engine would be ignored.
  trade->remove_option(trade->get_option("--engine"));
  trade->add_option("--pile", c.pile, "the reference's settled pile (default: the reference pours its own)");
  trade->add_option("--dt-fractions", c.dt_fractions, "time steps as fractions of the Rayleigh time (default 0.02 0.05 0.1 0.2 0.4)")
      ->check(cli::positive_number());
  trade->add_flag("--recompute", c.recompute, "recompute deviations, Pareto front and probes of OUT/tradeoff.json");
  trade->add_flag("--no-snapshot-row", c.no_snapshot_row, "leave out the snapshot-cost row (large scenes)");
  SweepArgs sw;
  auto* sweep = app.add_subcommand("sweep", "run a sweep file: every run in parallel processes, merged table, Beverloo fits");
  sweep->add_option("sweep", sw.file, "sweep file (TOML; see study/sweep_file.hpp and README)")->required();
  sweep->add_option("--out", sw.out, "output folder (default out/<sweep name>)");
  sweep->add_option("--set", sw.sets, "override a parameter of every run: section.key=value (repeatable)");
  sweep->add_option("--jobs", sw.jobs, "runs at once (default: the sweep file's, else the number of cores)")
      ->check(cli::integer_in(1, 1024));
  sweep->add_option("--threads", sw.threads, "threads per run (default: the sweep file's, else 1)")
      ->check(cli::integer_in(1, 256));
  sweep->add_option("--emit", sw.emit, "write the sweep out instead of running it: slurm or parallel")
      ->check(cli::one_of({"slurm", "parallel"}));
  sweep->add_flag("--merge", sw.merge, "only merge the finished runs into the table (after --emit)");
  sweep->add_flag("--quiet", sw.quiet, "no progress output");
  // `hopper export lammps SCENE` / `hopper import lammps DUMP_DIR --scene SCENE` (docs/lammps.md).
  std::string xformat, dump_dir;
  auto* exp = app.add_subcommand("export", "write a scene and its settled pile as another code's input (lammps)");
  exp->add_option("format", xformat, "lammps")->required()->check(cli::one_of({"lammps"}));
  add_common(exp, false);
  exp->add_option("--out", c.out, "output folder: in.hopper, data.hopper, dump/")->required();
  exp->add_option("--pile", c.pile, "the settled pile (pile.bin of `hopper fill`; default: fill first)");
  exp->add_option("--engine", c.engine, "engine that reads the pile or fills: dem (default) or box2d")
      ->check(cli::one_of({"dem", "box2d"}));
  exp->add_flag("--quiet", c.quiet, "no progress output");
  auto* imp = app.add_subcommand("import", "measure another code's run (a LAMMPS dump folder) as a hopper run");
  imp->add_option("format", xformat, "lammps")->required()->check(cli::one_of({"lammps"}));
  imp->add_option("dumps", dump_dir, "folder of dump.STEP.txt files written by the exported deck")->required();
  imp->add_option("--scene", c.scene_path, "the scene the deck was exported from")->required();
  imp->add_option("--set", c.sets, "override a parameter: section.key=value (as for the export)");
  imp->add_option("--out", c.out, "run folder for results.json")->required();
  bool markdown = false;
  auto* params = app.add_subcommand("params", "print every scene parameter with its default and range");
  params->add_flag("--markdown", markdown, "as the Markdown of docs/scene.md");
  // `hopper movie`: drawn by scripts/hopperplot/movie.py, which checks the values itself.
  std::vector<std::string> movie_runs, movie_flags;
  auto* movie = app.add_subcommand("movie", "draw a run (or two side by side) as an MP4/GIF movie of its snapshots");
  movie->add_option("runs", movie_runs, "RUN_DIR [RUN_DIR2] written by `hopper run --out`")->required()->expected(1, 2);
  for (auto [flag, doc] : {std::pair{"--out", "movie file, .mp4 or .gif, or .png for one still (default RUN_DIR/movie.mp4)"},
                           {"--color", "species (default), speed or force"},
                           {"--fps", "frames per second, 1 to 120"}, {"--dpi", "resolution"},
                           {"--from", "first frame, s since the outlet opened"}, {"--to", "last frame"}})
    movie->add_option_function<std::string>(
        flag, [&movie_flags, flag](const std::string& v) { movie_flags.insert(movie_flags.end(), {flag, v}); }, doc);
  // `hopper plot`: drawn by scripts/hopperplot/plot.py, which checks the values itself.
  std::vector<std::string> plot_args, plot_flags;
  auto* plot = app.add_subcommand("plot", "draw the figures a run (or a sweep of runs) supports, one PNG each");
  plot->add_option("results", plot_args, "results.json files or run directories")->required();
  for (auto [flag, doc] : {std::pair{"--out", "output folder (default: the run directory; ./plots for several)"},
                           {"--only", "draw only this figure (repeatable; NAME.png stem)"}, {"--dpi", "resolution"},
                           {"--force-levels", "force contours, m_S g* (default 10,35,50)"},
                           {"--speed-levels", "speed contours, m/s (default 0.015,0.06)"},
                           {"--map-top-mm", "top of the maps, mm (default Hb + 1.2 W)"}})
    plot->add_option_function<std::string>(
        flag, [&plot_flags, flag](const std::string& v) { plot_flags.insert(plot_flags.end(), {flag, v}); }, doc)
        ->trigger_on_parse();  // once per occurrence: --only repeats
  CompareRequest cmp;
  auto* compare = app.add_subcommand("compare", "compare two runs (or two sweeps): every shared metric against tolerances");
  compare->add_option("a", cmp.a, "results.json, a run directory or a sweep directory (table.json)")->required();
  compare->add_option("b", cmp.b, "the same for the other side")->required();
  compare->add_option("--tolerances", cmp.tolerances, "tolerance set (TOML; default by engines and scene hash)");
  compare->add_option("--report", cmp.report_dir, "write REPORT.md, plots and verdict.json into this folder");
  compare->footer(
      "Default tolerances: a golden side's own tolerances.toml (beside its results.json), else\n"
      "data/tolerances/regression.toml (same engine and scene sha256), dem_vs_box2d.toml (engines\n"
      "differ) or timestep.toml. Exit: 0 PASS, 1 FAIL (a metric out of tolerance), 2 bad input,\n"
      "3 NOTHING JUDGED (no rule of the set applies to any metric: the set does not fit these runs).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::report_parse_error(app, e, argc, argv);
  }
  if (*movie) {
    movie_runs.insert(movie_runs.end(), movie_flags.begin(), movie_flags.end());
    return run_python_tool("hopperplot.movie", movie_runs);
  }
  if (*plot) {
    plot_args.insert(plot_args.end(), plot_flags.begin(), plot_flags.end());
    return run_python_tool("hopperplot.plot", plot_args);
  }
  try {
    if (*run) return cmd_run(c, false);
    if (*clog) {
      c.sets.insert(c.sets.begin(), {"clog.unclog=remove_arch", "run.duration_s=10000",
                                     fmt::format("clog.avalanches={}", avalanches)});
      return cmd_run(c, false);
    }
    if (*fill) return cmd_run(c, true);
    if (*cstudy) {
      SweepOptions so{c.scene_path, overrides(c), c.out.empty() ? "out/clog_study" : c.out, cstudy_jobs, c.threads,
                      !c.quiet, ""};
      so.stop = &g_stop;
      std::signal(SIGINT, on_signal);
      fmt::print("{}", run_clog_study(study, so));
      return 0;
    }
    if (*check) return cmd_check(c);
    if (*params) return cmd_params(markdown);
    if (*trade) return cmd_tradeoff(c);
    if (*exp) return cmd_export_lammps(c);
    if (*imp) return cmd_import_lammps(c, dump_dir);
    if (*sweep) {
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      return cmd_sweep(sw, &g_stop);
    }
    if (*compare)
      return run_compare(cmp, [](const std::string& plan) { return run_python_tool("hopperplot.compare_plots", {plan}); });
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const Interrupted& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 130;
  } catch (const SimulationError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 0;
}
