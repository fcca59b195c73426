#include "cmd_sweep.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>

#include "app/input_checks.hpp"
#include "core/cpu_budget.hpp"
#include "core/input_error.hpp"
#include "io/results_json.hpp"
#include "study/sweep_emit.hpp"
#include "study/sweep_file.hpp"
#include "study/sweep_table.hpp"

namespace hopper {

int cmd_sweep(const SweepArgs& a, const volatile std::sig_atomic_t* stop) {
  const SweepFile f = read_sweep_file(a.file, a.sets);
  if (!a.emit.empty() && a.emit != "slurm" && a.emit != "parallel")
    throw InputError(fmt::format("--emit: '{}' is not one of slurm, parallel", a.emit));
  SweepOptions o;
  o.scene_path = f.scene_path, o.base = f.base;
  o.out_dir = a.out.empty() ? "out/" + std::filesystem::path(a.file).stem().string() : a.out;
  o.jobs = a.jobs > 0 ? a.jobs : f.jobs > 0 ? f.jobs : cpu_budget().usable();
  o.threads = a.threads > 0 ? a.threads : f.threads;
  o.progress = !a.quiet;
  o.stop = stop;
  const OutputFolder folder(o.out_dir);  // last: every refusal above leaves no folder behind
  SweepPlan plan = plan_sweep(o, f.rows);
  if (a.emit == "parallel") return fmt::print("{}", emit_parallel(f, o, plan)), 0;
  if (a.emit == "slurm") return fmt::print("{}", emit_slurm(f, o, plan)), 0;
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

}  // namespace hopper
