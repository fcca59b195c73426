// `hopper sweep SWEEP.toml`: runs (or writes out for GNU parallel / Slurm, or merges) a sweep.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <thread>

#include "app/cli_errors.hpp"
#include "app/commands.hpp"
#include "app/input_checks.hpp"
#include "core/cpu_budget.hpp"
#include "core/input_error.hpp"
#include "io/results_json.hpp"
#include "study/sweep_emit.hpp"
#include "study/sweep_file.hpp"
#include "study/sweep_table.hpp"

namespace hopper {
namespace {

// --emit: run the sweep here, or write it out for one of these.
enum class Emit { none, slurm, parallel };
constexpr std::pair<Emit, const char*> kEmits[] = {{Emit::slurm, "slurm"}, {Emit::parallel, "parallel"}};

struct SweepArgs {
  std::string file, out;
  Emit emit = Emit::none;
  std::vector<std::string> sets;
  int jobs = 0, threads = 0;  // 0: the sweep file's (or its default)
  bool merge = false, quiet = false;
};

// Exit code: 0 every run done, 1 some failed or are not done (listed), 2 bad input.
int cmd_sweep(const SweepArgs& a, const volatile std::sig_atomic_t* stop) {
  const SweepFile f = read_sweep_file(a.file, a.sets);
  SweepOptions o;
  o.scene_path = f.scene_path, o.base = f.base;
  o.out_dir = a.out.empty() ? "out/" + std::filesystem::path(a.file).stem().string() : a.out;
  o.jobs = a.jobs > 0 ? a.jobs : f.jobs > 0 ? f.jobs : cpu_budget().usable();
  o.threads = a.threads > 0 ? a.threads : f.threads;
  if (std::string note; a.emit == Emit::none && !a.merge) {  // emitted sweeps run on other machines
    o.threads = threads_per_job(o.jobs, o.threads, cpu_budget(), &note);
    if (!note.empty()) fmt::print(stderr, "{}\n", note);
  }
  o.progress = !a.quiet;
  o.stop = stop;
  const OutputFolder folder(o.out_dir);  // last: every refusal above leaves no folder behind
  SweepPlan plan = plan_sweep(o, f.rows);
  if (a.emit == Emit::parallel) return fmt::print("{}", emit_parallel(f, o, plan)), 0;
  if (a.emit == Emit::slurm) return fmt::print("{}", emit_slurm(f, o, plan)), 0;
  std::vector<SweepRun> runs;
  if (a.merge) {
    runs = plan.runs;
    for (auto& r : runs) {
      if (!std::filesystem::exists(r.dir + "/results.json")) {
        r.error = std::filesystem::exists(r.dir + "/checkpoint.bin") ? "interrupted (checkpoint)" : "not run";
        continue;
      }
      try {
        r.results = read_results(r.dir + "/results.json"), r.ok = true;
      } catch (const InputError& e) {
        r.error = e.what();
      }
    }
  } else {
    if (!a.quiet)
      fmt::print(stderr, "sweep {}: {} runs, {} piles, {} at once, {} thread(s) each, into {}\n", a.file,
                 plan.commands.size(), plan.piles.size(), o.jobs, o.threads, o.out_dir);
    runs = run_sweep(o, f.rows);
  }
  fmt::print("{}", merge_sweep(f, o.out_dir, runs));
  int failed = 0;
  for (const auto& r : runs)
    if (!r.ok) ++failed, fmt::print(stderr, "not done: {} ({}): {}\n", r.row.name, r.dir, r.error);
  fmt::print("written: {0}/table.{{json,csv,md}}{1}\n", o.out_dir,
             std::filesystem::exists(o.out_dir + "/beverloo.json") ? fmt::format(", {}/beverloo.json", o.out_dir) : "");
  return failed ? 1 : 0;
}

}  // namespace

void add_sweep(CLI::App& app, Commands& out) {
  auto sw = std::make_shared<SweepArgs>();
  auto* sweep = app.add_subcommand("sweep", "run a sweep file: every run in parallel processes, merged table, Beverloo fits");
  sweep->add_option("sweep", sw->file, "sweep file (TOML; see study/sweep_file.hpp and README)")->required();
  sweep->add_option("--out", sw->out, "output folder (default out/<sweep name>)");
  sweep->add_option("--set", sw->sets, "override a parameter of every run: section.key=value (repeatable)");
  sweep->add_option("--jobs", sw->jobs, "runs at once (default: the sweep file's, else the number of cores)")
      ->check(cli::integer_in(1, 1024));
  sweep->add_option("--threads", sw->threads, "threads per run (default: the sweep file's, else 1)")
      ->check(cli::integer_in(1, 256));
  std::vector<std::string> emits;
  for (const auto& [e, name] : kEmits) emits.emplace_back(name);
  sweep->add_option_function<std::string>(
           "--emit",
           [sw](const std::string& v) {
             for (const auto& [e, name] : kEmits)
               if (v == name) sw->emit = e;
           },
           "write the sweep out instead of running it: slurm or parallel")
      ->check(cli::one_of(emits));
  sweep->add_flag("--merge", sw->merge, "only merge the finished runs into the table (after --emit)");
  sweep->add_flag("--quiet", sw->quiet, "no progress output");
  out.push_back({sweep, [sw] { return cmd_sweep(*sw, stop_on_signals()); }});
}

}  // namespace hopper
