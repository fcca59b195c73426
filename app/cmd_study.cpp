// `hopper clog-study`, `clog-tradeoff` and `tradeoff`: studies of one scene over many runs.
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "app/cli_errors.hpp"
#include "app/commands.hpp"
#include "app/input_checks.hpp"
#include "core/input_error.hpp"
#include "core/scene_reader.hpp"
#include "study/clog_study.hpp"
#include "study/clog_tradeoff.hpp"
#include "study/sweep.hpp"
#include "study/tradeoff.hpp"

namespace hopper {
namespace {

struct TradeArgs : SceneArgs {
  bool no_snapshot_row = false, recompute = false;
  std::vector<double> dt_fractions;
};

int cmd_tradeoff(const TradeArgs& c) {
  const auto ov = overrides(c);
  const Scene s = read_scene(c.scene_path, ov);  // validate before hours of work
  if (!c.pile.empty()) require_readable("--pile", c.pile, "pile file");
  const std::string out = c.out.empty() ? "out/tradeoff_" + std::filesystem::path(s.source).stem().string() : c.out;
  if (c.recompute) require_readable("--recompute:", out + "/tradeoff.json", "trade study", "no trade study to recompute");
  const OutputFolder folder(out);
  LadderOptions lo;
  if (!c.dt_fractions.empty()) lo.dt_fractions = c.dt_fractions;
  lo.snapshot_row = !c.no_snapshot_row;
  const auto* stop = stop_on_signals();
  const auto rows = c.recompute ? recompute_tradeoff(c.scene_path, ov, out)
                                : run_tradeoff(c.scene_path, ov, default_ladder(c.scene_path, ov, lo), out,
                                               c.threads, !c.quiet, c.pile, stop);
  write_tradeoff(out, rows);
  fmt::print("{}", tradeoff_markdown(rows));
  fmt::print("written: {}/tradeoff.{{md,csv,json}}; plot: /usr/bin/python3 scripts/plot_tradeoff.py {}\n", out, out);
  return 0;
}

struct ClogTradeArgs : SceneArgs {
  ClogStudy study = [] {
    ClogStudy s;
    s.ratios = {3, 3.5}, s.mixtures = {0}, s.avalanches = 100, s.cap_s = 150;
    return s;
  }();
  std::vector<std::string> youngs;  // as typed: each names its folder
  bool box2d = false, recompute = false;
  int jobs = 1;
};

int cmd_clog_tradeoff(const ClogTradeArgs& c) {
  SweepOptions so{c.scene_path, overrides(c), c.out.empty() ? "out/clog_tradeoff" : c.out, c.jobs, c.threads,
                  !c.quiet, ""};
  // Every setting checked (and, with --recompute, the study found) before OUT is touched.
  const auto ladder = clog_trade_ladder(c.scene_path, so.base, c.youngs, c.box2d);
  check_clog_tradeoff(ladder, c.study, so);
  if (c.recompute && !has_clog_tradeoff(ladder, so.out_dir))
    throw InputError(fmt::format("--recompute: {0} holds no clogging trade study of these settings "
                                 "(no {0}/{1}/clogging_study.json)",
                                 so.out_dir, ladder.front().name));
  const OutputFolder folder(so.out_dir);
  so.stop = stop_on_signals(false);
  // Each setting's folder held as `hopper clog-study` holds it: a study run into it by hand would clash.
  const auto points =
      c.recompute ? summarize_clog_tradeoff(ladder, c.study, so)
                  : run_clog_tradeoff(ladder, c.study, so, [](const ClogStudy& st, const SweepOptions& o) {
                      const OutputFolder setting(o.out_dir);
                      run_clog_study(st, o);
                    });
  write_clog_tradeoff(so.out_dir, points);
  fmt::print("{}", clog_tradeoff_markdown(points));
  fmt::print("written: {}/clog_tradeoff.{{md,csv,json}}\n", so.out_dir);
  return 0;
}

}  // namespace

void add_clog_tradeoff(CLI::App& app, Commands& out) {
  auto c = std::make_shared<ClogTradeArgs>();
  auto* sub = app.add_subcommand("clog-tradeoff",
                                 "mean avalanche size against a softened Young's modulus (and Box2D): which keep <s> "
                                 "within its error, at what cost");
  add_scene_options(sub, *c, true);
  sub->remove_option(sub->get_option("--engine"));  // the settings name their engines
  sub->add_option("--youngs", c->youngs, "Young's moduli E (Pa), the first the reference; each runs into OUT/dem_E<E> "
                                         "(default: the scene's E and E/3.33, /10, /33.3)");
  sub->add_flag("--box2d", c->box2d, "add a Box2D setting (OUT/box2d)");
  sub->add_option("--ratios", c->study.ratios, "outlet sizes D/d (default 3 3.5)")->check(cli::positive_number());
  sub->add_option("--mixtures", c->study.mixtures, "big-grain mass fractions X_B (default 0)");
  sub->add_option("--avalanches", c->study.avalanches, "completed avalanches per run (default 100)")
      ->check(cli::integer_in(2, 1000000));
  sub->add_option("--cap-s", c->study.cap_s, "simulated seconds per run at most (default 150)")
      ->check(cli::positive_number());
  sub->add_option("--jobs", c->jobs, "runs at once (processes) within a setting")->check(cli::integer_in(1, 1024));
  sub->add_flag("--recompute", c->recompute, "rebuild the summary from OUT's setting folders without running");
  out.push_back({sub, [c] { return cmd_clog_tradeoff(*c); }});
}

void add_clog_study(CLI::App& app, Commands& out) {
  auto c = std::make_shared<SceneArgs>();
  auto study = std::make_shared<ClogStudy>();
  auto jobs = std::make_shared<int>(1);
  auto* cstudy = app.add_subcommand("clog-study", "clogging over D/d, X_B and engines (a resumable sweep of `clog` runs)");
  add_scene_options(cstudy, *c, true);
  cstudy->add_option("--avalanches", study->avalanches, "completed avalanches per run")->check(cli::integer_in(2, 1000000));
  cstudy->add_option("--cap-s", study->cap_s, "simulated seconds per run at most")->check(cli::positive_number());
  cstudy->add_option("--ratios", study->ratios, "outlet sizes D/d (d: mass-mean diameter)")->check(cli::positive_number());
  cstudy->add_option("--mixtures", study->mixtures, "big-grain mass fractions X_B");
  cstudy->add_option("--engines", study->engines, "dem and/or box2d");
  cstudy->add_option("--jobs", *jobs, "runs at once (processes, one thread each by default)")
      ->check(cli::integer_in(1, 1024));
  out.push_back({cstudy, [c, study, jobs] {
                   SweepOptions so{c->scene_path, overrides(*c), c->out.empty() ? "out/clog_study" : c->out, *jobs,
                                   c->threads, !c->quiet, ""};
                   so.stop = stop_on_signals(false);
                   const OutputFolder folder(so.out_dir);  // held: a second study would truncate the runs' log.txt
                   fmt::print("{}", run_clog_study(*study, so));  // the table, then each mixture's fits
                   // The last line, as sweep's: where the table and the fits were written.
                   fmt::print("written: {0}/clogging_study.{{md,json}} (table and mean-size fits)\n", so.out_dir);
                   return 0;
                 }});
}

void add_tradeoff(CLI::App& app, Commands& out) {
  auto c = std::make_shared<TradeArgs>();
  auto* trade = app.add_subcommand("tradeoff", "run the scene at a ladder of cheaper settings: cost vs error, Pareto front");
  add_scene_options(trade, *c, true);
  // The study runs the DEM ladder and a Box2D row itself: an --engine would be ignored.
  trade->remove_option(trade->get_option("--engine"));
  trade->add_option("--pile", c->pile, "the reference's settled pile (default: the reference pours its own)");
  trade->add_option("--dt-fractions", c->dt_fractions, "time steps as fractions of the Rayleigh time (default 0.02 0.05 0.1 0.2 0.4)")
      ->check(cli::positive_number());
  trade->add_flag("--recompute", c->recompute, "recompute deviations, Pareto front and probes of OUT/tradeoff.json");
  trade->add_flag("--no-snapshot-row", c->no_snapshot_row, "leave out the snapshot-cost row (large scenes)");
  out.push_back({trade, [c] { return cmd_tradeoff(*c); }});
}

}  // namespace hopper
