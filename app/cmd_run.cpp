// `hopper run`, `clog`, `fill` and `check`: one scene, one run (or only its check).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli_errors.hpp"
#include "app/commands.hpp"
#include "app/input_checks.hpp"
#include "core/material.hpp"
#include "core/scene_reader.hpp"
#include "io/results_json.hpp"
#include "run/derived.hpp"
#include "run/engines.hpp"
#include "run/reduction_note.hpp"
#include "run/run.hpp"

namespace hopper {
namespace {

struct RunArgs : SceneArgs {
  bool resume = false, pile_any_fill = false, no_snapshots = false;
};

// The line a finished run ends with: the scene file and the overrides that make this run
// differ from it, what it measured; for a documented reduction, a second line with the
// measured bias beside this run's error bar.
void print_summary(const Scene& s, const Results& r, const std::string& out, bool fill_only, const std::string& ov) {
  const std::string what = ov.empty() ? s.source : fmt::format("{} (--set {})", s.source, ov);
  if (fill_only) {
    fmt::print("{}: {} grains, pile written to {}/pile.bin (bulk packing {:.4f})\n", what, r.grains, out,
               r.bulk_packing());
  } else if (s.kind == SceneKind::hopper) {
    const std::string flow = flow_verdict(s, r);
    fmt::print("{}: {} grains, {}, bulk packing {:.4f}, {:.3g} particle-steps/s; results in {}/results.json\n",
               what, r.grains, flow, r.bulk_packing(), r.timing.particle_steps_per_s, out);
    if (r.reduction) fmt::print("{}: {}\n", s.source, reduction_beside_error(r));
  } else {
    fmt::print("{}: {} grains, {} steps, {:.3g} particle-steps/s; results in {}/results.json\n", what, r.grains,
               r.timing.steps, r.timing.particle_steps_per_s, out);
  }
}

// A documented reduction says so before any work (stderr, like every note).
void note_reduction(const Scene& s) {
  if (s.reduction) fmt::print(stderr, "note: {}: {}\n", s.source, reduction_line(reduction_info(*s.reduction)));
}

int cmd_run(const RunArgs& c, bool fill_only) {
  // Ctrl-C is caught from the start: a shell starts background jobs with SIGINT ignored, so a
  // signal before this line would be lost, and one during the set-up stops at the first step.
  const auto* stop = stop_on_signals();
  const Scene s = load_scene(c);
  require_stable(s);
  note_reduction(s);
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
  opt.stop = stop;
  const Results r = run_scene(s, *sim, opt).results;
  write_results(out + (fill_only ? "/fill.json" : "/results.json"), r);
  std::filesystem::remove(out + "/checkpoint.bin");  // the run is complete
  print_summary(s, r, out, fill_only, override_changes(c, s));
  return 0;
}

// The cost of a run at the cap, and for an adaptive run (run.target_rel_error) where it
// is expected to stop (run/derived.hpp expected_stop: an estimate, labelled so).
void print_cost(const Scene& s, const std::vector<Derived>& derived) {
  const auto value = [&](std::string_view name) -> double {
    for (const auto& d : derived)
      if (d.name == name) return d.value;
    return NAN;
  };
  const double cap = value("estimated_wall_s_1_thread");
  const bool adaptive = s.kind == SceneKind::hopper && s.run.target_rel_error > 0;
  fmt::print("  cost on 1 thread at {:.2g} particle-steps/s: {:.3g} s{}\n", kParticleStepsPerS, cap,
             adaptive ? fmt::format(" at the cap (run.duration_s = {:g} s measured)", s.run.duration_s) : "");
  if (!adaptive) return;
  const TargetSeries& q = target_series(s.run.target_quantity);
  const std::string target = fmt::format("run.target_rel_error = {:g} on {}.{}", s.run.target_rel_error, q.observer,
                                         q.series);
  const ExpectedStop e = expected_stop(s);
  if (!std::isfinite(e.measured_s)) {
    fmt::print("  adaptive stop ({}): no estimate of when for this quantity; the cap bounds the cost\n", target);
    return;
  }
  fmt::print("  adaptive stop ({}): expected after about {:.2g} s measured, {:.3g} s on 1 thread (estimate: "
             "relative error {:g}/sqrt(grains out) at {:.0f} grains/s from Beverloo, docs/physics.md \"Expected "
             "stop\")\n",
             target, e.measured_s, value("expected_wall_s_1_thread"), kExpectedFano, e.grains_per_s);
}

int cmd_check(const SceneArgs& c) {
  const Scene s = load_scene(c);
  const auto st = stability(s);
  fmt::print("{}: valid ({} scene)\n", s.source, s.kind == SceneKind::hopper ? "hopper" : "free");
  const auto derived = derived_quantities(s);
  for (const auto& d : derived)
    fmt::print("  {:<28} {:>14.6g} {:<6} {}\n", d.name, d.value, d.unit, d.doc);
  fmt::print("  stability limit set by {}\n", st.limiting);
  print_cost(s, derived);
  if (const std::string ov = override_changes(c, s); !ov.empty()) fmt::print("  --set changes {}\n", ov);
  if (s.reduction) fmt::print("  {}\n", reduction_line(reduction_info(*s.reduction)));
  if (!st.ok) {
    fmt::print(stderr, "{}\n", st.message);
    return s.time.allow_unstable ? 0 : 2;
  }
  return 0;
}

}  // namespace

void add_run(CLI::App& app, Commands& out) {
  auto c = std::make_shared<RunArgs>();
  auto* run = app.add_subcommand("run", "run a scene: fill (or --pile), open the outlet, measure");
  add_scene_options(run, *c, true);
  run->add_option("--pile", c->pile, "start from a settled pile written by `hopper fill` or an earlier run");
  run->add_flag("--resume", c->resume, "continue an interrupted run from OUT/checkpoint.bin (bit-identical)");
  run->add_flag("--pile-any-fill", c->pile_any_fill, "accept a --pile of another time step or material (trade studies)");
  run->add_flag("--no-snapshots", c->no_snapshots, "write no snapshot files");
  out.push_back({run, [c] { return cmd_run(*c, false); }});
}

// `hopper clog`: an ordinary run that unclogs (remove_arch unless --set says otherwise)
// and stops after N completed avalanches; run.duration_s (default 10^4 s here) is the cap.
void add_clog(CLI::App& app, Commands& out) {
  auto c = std::make_shared<RunArgs>();
  auto avalanches = std::make_shared<std::int64_t>(0);
  auto* clog = app.add_subcommand("clog", "run until N avalanches completed, removing each clogging arch");
  add_scene_options(clog, *c, true);
  clog->add_option("--avalanches", *avalanches, "completed avalanches to measure")->required()->check(cli::integer_in(1, 1000000000));
  clog->add_option("--pile", c->pile, "start from a settled pile");
  clog->add_flag("--resume", c->resume, "continue an interrupted run from OUT/checkpoint.bin (bit-identical)");
  out.push_back({clog, [c, avalanches] {
                   c->sets.insert(c->sets.begin(), {"clog.unclog=remove_arch", "run.duration_s=10000",
                                                    fmt::format("clog.avalanches={}", *avalanches)});
                   return cmd_run(*c, false);
                 }});
}

void add_fill(CLI::App& app, Commands& out) {
  auto c = std::make_shared<RunArgs>();
  auto* fill = app.add_subcommand("fill", "pour and settle; write the pile that runs with any outlet start from");
  add_scene_options(fill, *c, true);
  out.push_back({fill, [c] { return cmd_run(*c, true); }});
}

void add_check(CLI::App& app, Commands& out) {
  auto c = std::make_shared<SceneArgs>();
  auto* check = app.add_subcommand("check", "validate a scene and print its derived quantities");
  add_scene_options(check, *c, false);
  out.push_back({check, [c] { return cmd_check(*c); }});
}

}  // namespace hopper
