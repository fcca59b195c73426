// `hopper sweep SWEEP.toml`: runs (or writes out for GNU parallel / Slurm, or merges) a sweep.
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <thread>

#include "app/cli_errors.hpp"
#include "app/commands.hpp"
#include "app/input_checks.hpp"
#include "core/cpu_budget.hpp"
#include "core/input_error.hpp"
#include "io/results_json.hpp"
#include "io/sweep_table_io.hpp"
#include "study/adaptive_sweep.hpp"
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
  int replicas = -1;          // -1: the sweep file's (or 1)
  double replicas_target = NAN;  // NaN: the sweep file's replicas_target (or none)
  int replicas_max = -1;         // -1: the sweep file's replicas_max
  bool merge = false, quiet = false;
  // --slurm-*: over the sweep file's [slurm]; "" and -1: not given.
  std::string slurm_time, slurm_pile_time, slurm_mem, slurm_partition, slurm_account;
  std::vector<std::string> slurm_directives;  // after the file's (Slurm takes the last of a repeated option)
  int slurm_signal_lead = -1, slurm_max_requeues = -1;
};

// The command line's --slurm-* over the file's [slurm], each checked as the file's are.
SlurmSettings slurm_settings(const SweepArgs& a, SlurmSettings s, const std::string& file) {
  const bool given = !a.slurm_time.empty() || !a.slurm_pile_time.empty() || !a.slurm_mem.empty() ||
                     !a.slurm_partition.empty() || !a.slurm_account.empty() || !a.slurm_directives.empty() ||
                     a.slurm_signal_lead >= 0 || a.slurm_max_requeues >= 0;
  if (given && a.emit != Emit::slurm) throw InputError("--slurm-*: these set the scheduler's requests: give --emit slurm");
  if (!a.slurm_time.empty()) slurm_time_s(a.slurm_time, "--slurm-time"), s.time = a.slurm_time;
  if (!a.slurm_pile_time.empty()) slurm_time_s(a.slurm_pile_time, "--slurm-pile-time"), s.pile_time = a.slurm_pile_time;
  if (!a.slurm_mem.empty()) check_slurm_mem(a.slurm_mem, "--slurm-mem"), s.mem = a.slurm_mem;
  if (!a.slurm_partition.empty()) check_slurm_name(a.slurm_partition, "--slurm-partition"), s.partition = a.slurm_partition;
  if (!a.slurm_account.empty()) check_slurm_name(a.slurm_account, "--slurm-account"), s.account = a.slurm_account;
  for (const auto& d : a.slurm_directives) check_slurm_directive(d, "--slurm-directive"), s.directives.push_back(d);
  if (a.slurm_signal_lead >= 0) s.signal_lead_s = a.slurm_signal_lead;
  if (a.slurm_max_requeues >= 0) s.max_requeues = a.slurm_max_requeues;
  check_slurm_settings(s, file);
  return s;
}

// Exit code: 0 every run done, 1 some failed or are not done (listed), 2 bad input.
int cmd_sweep(const SweepArgs& a, const volatile std::sig_atomic_t* stop) {
  SweepFile f = read_sweep_file(a.file, a.sets, a.replicas, a.replicas_target, a.replicas_max);
  f.slurm = slurm_settings(a, f.slurm, a.file);
  if (f.adaptive() && a.emit != Emit::none)
    throw InputError(fmt::format(
        "{}: replicas_target (or --replicas-target): adaptive replicas cannot be emitted (--emit {}): which piles a "
        "point needs is known only as its runs finish; run the sweep locally, or emit it with fixed replicas = N "
        "(without replicas_target)",
        a.file, a.emit == Emit::slurm ? "slurm" : "parallel"));
  check_replicas_quantity(f);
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
  if (a.emit == Emit::parallel) return fmt::print("{}", emit_parallel(f, o)), 0;
  if (a.emit == Emit::slurm) return fmt::print("{}", emit_slurm(f, o)), 0;
  // --merge: the runs that exist, read; else run (finished runs are read, not rerun).
  const auto read_existing = [&](const std::vector<SweepRow>& rows) {
    std::vector<SweepRun> runs = plan_sweep(o, rows).runs;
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
    return runs;
  };
  const auto run_rows = [&](const std::vector<SweepRow>& rows) {
    if (!a.quiet) {
      const SweepPlan plan = plan_sweep(o, rows);
      fmt::print(stderr, "sweep {}: {} runs, {} piles, {} at once, {} thread(s) each, into {}\n", a.file,
                 plan.commands.size(), plan.piles.size(), o.jobs, o.threads, o.out_dir);
    }
    return run_sweep(o, rows);
  };
  std::vector<SweepRun> runs;
  if (f.adaptive())
    runs = a.merge ? run_adaptive_sweep(f, o, read_existing) : run_adaptive_sweep(f, o, run_rows);
  else
    runs = a.merge ? read_existing(f.rows) : run_rows(f.rows);
  fmt::print("{}", merge_sweep(f, o.out_dir, runs));
  int failed = 0;
  for (const auto& r : runs)
    if (!r.ok) ++failed, fmt::print(stderr, "not done: {} ({}): {}\n", r.row.name, r.dir, r.error);
  fmt::print("written: {0}/table.{{json,csv,md}}{1}\n", o.out_dir,
             std::filesystem::exists(o.out_dir + "/beverloo.json") ? fmt::format(", {}/beverloo.json", o.out_dir) : "");
  if (f.adaptive()) fmt::print("{}\n", adaptive_summary(read_sweep_table(o.out_dir + "/table.json")));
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
  sweep->add_option("--replicas", sw->replicas,
                    "independent piles per point, in [1, 64] (default: the sweep file's `replicas`, else 1)");
  sweep->add_option("--replicas-target", sw->replicas_target,
                    "adaptive replicas: add piles per point until the pooled relative error of replicas_quantity is "
                    "at most this, in (0, 1] (over the sweep file's replicas_target; needs a cap)")
      ->check(CLI::Validator(
          [](const std::string& v) {  // NaN passes a Range check and would read as "not given"
            double d = NAN;
            try {
              d = std::stod(v);
            } catch (const std::exception&) {
            }
            return std::isfinite(d) && d > 0 && d <= 1 ? std::string()
                                                         : std::string("must be a number in (0, 1]: the pooled "
                                                                       "relative error to reach, e.g. 0.01");
          },
          "(0, 1]"));
  sweep->add_option("--replicas-max", sw->replicas_max,
                    "adaptive replicas: the most runs per point, in [replicas, 64] (over the sweep file's replicas_max)");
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
  sweep->add_option("--slurm-time", sw->slurm_time,
                    "--emit slurm: each run's time limit (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS; over [slurm] time)");
  sweep->add_option("--slurm-pile-time", sw->slurm_pile_time, "--emit slurm: each pile's time limit (default: the runs')");
  sweep->add_option("--slurm-mem", sw->slurm_mem, "--emit slurm: memory per job, e.g. 4G or 800M");
  sweep->add_option("--slurm-partition", sw->slurm_partition, "--emit slurm: the partition");
  sweep->add_option("--slurm-account", sw->slurm_account, "--emit slurm: the account to charge");
  sweep->add_option("--slurm-directive", sw->slurm_directives,
                    "--emit slurm: an #SBATCH line's content for every job, e.g. --slurm-directive=--qos=long (repeatable)");
  sweep->add_option("--slurm-signal-lead", sw->slurm_signal_lead,
                    "--emit slurm: seconds before the time limit that a job is sent TERM to checkpoint (default 120)")
      ->check(cli::integer_in(1, 65535));
  sweep->add_option("--slurm-max-requeues", sw->slurm_max_requeues,
                    "--emit slurm: how often a task stopped at its limit is requeued (default 10)")
      ->check(cli::integer_in(0, 1000));
  sweep->add_flag("--merge", sw->merge, "only merge the finished runs into the table (after --emit)");
  sweep->add_flag("--quiet", sw->quiet, "no progress output");
  out.push_back({sweep, [sw] { return cmd_sweep(*sw, stop_on_signals()); }});
}

}  // namespace hopper
