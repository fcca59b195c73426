#include "study/sweep_emit.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <filesystem>

#include "io/atomic_file.hpp"

namespace hopper {
namespace fs = std::filesystem;
namespace {

std::string quote(const std::string& s) {  // for a POSIX shell
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+@%") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) c == '\'' ? q.append("'\\''") : q.append(1, c);
  q.push_back('\'');
  return q;
}

std::string command(const std::string& exe, const std::vector<std::string>& args) {
  std::string c = quote(exe);
  for (const auto& a : args) c.append(" ").append(quote(a));
  return c;
}

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

// One line per pile: skipped when made. One line per run: skipped when finished, resumed
// when interrupted; its log beside its results.
void write_job_lists(const SweepOptions& o, const SweepPlan& plan, const std::string& exe) {
  std::string piles, runs;
  for (const auto& c : plan.piles) {
    const std::string d = quote(absolute(c.dir));
    piles += fmt::format("mkdir -p {0} && {{ [ -e {0}/pile.bin ] || {1}; }} > {0}/log.txt 2>&1\n", d,
                         command(exe, c.args));
  }
  for (const auto& c : plan.commands) {
    const std::string d = quote(absolute(c.dir));
    runs += fmt::format("mkdir -p {0} && {{ [ -e {0}/results.json ] || {1} $([ -e {0}/checkpoint.bin ] && echo "
                        "--resume); }} >> {0}/log.txt 2>&1\n",
                        d, command(exe, c.args));
  }
  write_atomic_text(o.out_dir + "/piles.jobs", piles);
  write_atomic_text(o.out_dir + "/runs.jobs", runs);
}

void write_script(const std::string& path, const std::string& text) {
  write_atomic_text(path, text);
  chmod(path.c_str(), 0755);
}

std::string exe_path(const SweepOptions& o) {
  return o.exe.empty() ? fs::read_symlink("/proc/self/exe").string() : absolute(o.exe);
}

std::string merge_line(const SweepFile& f, const SweepOptions& o, const std::string& exe) {
  std::vector<std::string> args = {"sweep", absolute(f.path), "--out", absolute(o.out_dir), "--merge"};
  for (const auto& v : f.cli_sets) args.push_back("--set"), args.push_back(v);
  return command(exe, args);
}

}  // namespace

std::string emit_parallel(const SweepFile& f, const SweepOptions& o, const SweepPlan& plan) {
  const std::string exe = exe_path(o), dir = absolute(o.out_dir);
  fs::create_directories(dir);
  write_job_lists(o, plan, exe);
  write_script(o.out_dir + "/run_parallel.sh",
               fmt::format("#!/usr/bin/env bash\n"
                           "# GNU parallel: the piles, then the runs, then the merged table. On many hosts (a shared\n"
                           "# file system at the same path): PARALLEL_OPTS='--sshloginfile hosts.txt' bash {0}/run_parallel.sh\n"
                           "set -euo pipefail\n"
                           "cd {0}\n"
                           "jobs=${{JOBS:-{1}}}\n"
                           "parallel --will-cite ${{PARALLEL_OPTS:-}} --halt now,fail=1 -j \"$jobs\" < piles.jobs\n"
                           "parallel --will-cite ${{PARALLEL_OPTS:-}} -j \"$jobs\" < runs.jobs || true  # failed runs are listed by the merge\n"
                           "{2}\n",
                           quote(dir), std::max(1, o.jobs), merge_line(f, o, exe)));
  return fmt::format("written: {0}/piles.jobs ({1} piles), {0}/runs.jobs ({2} runs), {0}/run_parallel.sh\n"
                     "run:     bash {0}/run_parallel.sh   (JOBS=N for N at once)\n",
                     dir, plan.piles.size(), plan.commands.size());
}

std::string emit_slurm(const SweepFile& f, const SweepOptions& o, const SweepPlan& plan) {
  const std::string exe = exe_path(o), dir = absolute(o.out_dir);
  fs::create_directories(dir);
  write_job_lists(o, plan, exe);
  auto array_job = [&](const char* name, const char* list, std::size_t n) {
    return fmt::format("#!/usr/bin/env bash\n"
                       "#SBATCH --job-name=hopper-{0}\n"
                       "#SBATCH --array=1-{1}\n"
                       "#SBATCH --cpus-per-task={2}\n"
                       "#SBATCH --output={3}/slurm-{0}-%A_%a.out\n"
                       "# One line of {4} per array task.\n"
                       "set -euo pipefail\n"
                       "cd {3}\n"
                       "line=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" {4})\n"
                       "bash -c \"$line\"\n",
                       name, n, o.threads, quote(dir), list);
  };
  if (!plan.piles.empty()) write_script(o.out_dir + "/piles.sbatch", array_job("piles", "piles.jobs", plan.piles.size()));
  write_script(o.out_dir + "/runs.sbatch", array_job("runs", "runs.jobs", plan.commands.size()));
  write_script(o.out_dir + "/merge.sbatch", fmt::format("#!/usr/bin/env bash\n"
                                                        "#SBATCH --job-name=hopper-merge\n"
                                                        "#SBATCH --output={0}/slurm-merge-%j.out\n"
                                                        "set -euo pipefail\n"
                                                        "{1}\n",
                                                        quote(dir), merge_line(f, o, exe)));
  std::string submit = fmt::format("#!/usr/bin/env bash\n"
                                   "# Submits the sweep: the runs start when every pile is made, the merge when every run "
                                   "has ended.\nset -euo pipefail\ncd {}\n",
                                   quote(dir));
  if (!plan.piles.empty())
    // --kill-on-invalid-dep: a failed pile job cancels the runs (Slurm's default leaves them pending
    // forever, DependencyNeverSatisfied, and the merge with them); the merge then lists them as not run.
    submit += "p=$(sbatch --parsable piles.sbatch)\n"
              "r=$(sbatch --parsable --kill-on-invalid-dep=yes --dependency=afterok:${p%%;*} runs.sbatch)\n";
  else
    submit += "r=$(sbatch --parsable runs.sbatch)\n";
  submit += "sbatch --dependency=afterany:${r%%;*} merge.sbatch\n";
  write_script(o.out_dir + "/submit.sh", submit);
  return fmt::format("written: {0}/runs.sbatch (array of {1}){2}, {0}/merge.sbatch, {0}/submit.sh\n"
                     "submit:  bash {0}/submit.sh\n",
                     dir, plan.commands.size(),
                     plan.piles.empty() ? "" : fmt::format(", {}/piles.sbatch (array of {})", dir, plan.piles.size()));
}

}  // namespace hopper
