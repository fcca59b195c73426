#include "study/sweep_emit.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <filesystem>
#include <sstream>
#include <toml++/toml.h>

#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "io/sweep_table_io.hpp"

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

// The binary is the scripts' HOPPER, so that one variable moves it.
std::string command(const std::vector<std::string>& args) {
  std::string c = "\"$HOPPER\"";
  for (const auto& a : args) c.append(" ").append(quote(a));
  return c;
}

void write_script(const std::string& path, const std::string& text) {
  write_atomic_text(path, text);
  chmod(path.c_str(), 0755);
}

std::string exe_path(const SweepOptions& o) {
  return o.exe.empty() ? fs::read_symlink("/proc/self/exe").string() : fs::absolute(o.exe).lexically_normal().string();
}

// input/: the base scene resolved (its `extends` and grain files folded in; the same scene
// hash, so the same piles) and the sweep file pointing at it.
void write_inputs(const SweepFile& f, const std::string& dir) {
  fs::create_directories(dir + "/input");
  write_atomic_text(dir + "/input/scene.toml",
                    fmt::format("# {} resolved by `hopper sweep --emit`: every parameter, the base of sweep.toml\n{}",
                                fs::path(f.scene_path).filename().string(), canonical_toml(read_scene(f.scene_path))));
  toml::table t = toml::parse_file(f.path);  // read before: valid
  t.insert_or_assign("scene", "scene.toml");
  t.erase("slurm");  // in the .sbatch files, with the command line's over it
  if (f.replicas > 1 || t.contains("replicas")) t.insert_or_assign("replicas", f.replicas);  // --replicas included
  std::ostringstream s;
  s << "# " << fs::path(f.path).filename().string()
    << " as emitted by `hopper sweep --emit`: its scene beside it, its [slurm] in the .sbatch files\n"
    << t << "\n";
  write_atomic_text(dir + "/input/sweep.toml", s.str());
}

// The plan over input/scene.toml, its paths relative to the sweep's folder.
SweepPlan work_plan(const SweepFile& f, const SweepOptions& o) {
  SweepOptions w = o;
  w.scene_path = o.out_dir + "/input/scene.toml";
  SweepPlan plan = plan_sweep(w, f.rows);
  for (auto* list : {&plan.piles, &plan.commands})
    for (auto& c : *list) {
      c.dir = table_relative(o.out_dir, c.dir);
      c.args[1] = table_relative(o.out_dir, c.args[1]);  // the scene, after `run` or `fill`
      for (std::size_t k = 2; k < c.args.size(); ++k)
        if (c.args[k - 1] == "--out" || c.args[k - 1] == "--pile") c.args[k] = table_relative(o.out_dir, c.args[k]);
    }
  return plan;
}

// One line per pile: skipped when made. One line per run: skipped when finished, resumed
// when interrupted; its log beside its results. Lines in the plan's order, longest first by
// estimated cost (study/sweep_order.hpp): GNU parallel starts them in that order, and a
// Slurm array's tasks are usually started by index. `exec`: the line's process is hopper
// itself, so a signal sent to it reaches hopper (which checkpoints).
void write_job_lists(const SweepOptions& o, const SweepPlan& plan) {
  std::string piles, runs;
  for (const auto& c : plan.piles) {
    const std::string d = quote(c.dir);
    piles += fmt::format("mkdir -p {0} && {{ [ -e {0}/pile.bin ] || exec {1} >> {0}/log.txt 2>&1; }}\n", d,
                         command(c.args));
  }
  for (const auto& c : plan.commands) {
    const std::string d = quote(c.dir);
    runs += fmt::format("mkdir -p {0} && {{ [ -e {0}/results.json ] || exec {1} $([ -e {0}/checkpoint.bin ] && echo "
                        "--resume) >> {0}/log.txt 2>&1; }}\n",
                        d, command(c.args));
  }
  write_atomic_text(o.out_dir + "/piles.jobs", piles);
  write_atomic_text(o.out_dir + "/runs.jobs", runs);
}

// The start of run_parallel.sh and submit.sh: where everything is, each overridable.
std::string work_prologue(const std::string& exe) {
  return fmt::format(
      "# HOPPER_WORK: this sweep's folder, where every path starts (default: the folder of this script);\n"
      "# HOPPER: the hopper binary (default: the one that wrote these files; its checkpoints resume in it).\n"
      "export HOPPER_WORK=${{HOPPER_WORK:-$(cd \"$(dirname \"$0\")\" && pwd)}}\n"
      "export HOPPER=${{HOPPER:-{0}}}\n"
      "case $HOPPER in /*) ;; */*) HOPPER=$PWD/$HOPPER ;; esac  # a relative path: from where this was typed\n"
      "command -v \"$HOPPER\" > /dev/null || {{ echo \"$0: no hopper binary at $HOPPER: set HOPPER=path/to/hopper\" >&2; "
      "exit 2; }}\n"
      "cd \"$HOPPER_WORK\"\n",
      quote(exe));
}

std::string merge_line(const SweepFile& f) {
  std::vector<std::string> args = {"sweep", "input/sweep.toml", "--out", ".", "--merge"};
  for (const auto& v : f.cli_sets) args.push_back("--set"), args.push_back(v);
  return command(args);
}

// The #SBATCH lines every job shares, after its own: the site's settings, then the user's lines.
std::string site_lines(const SlurmSettings& s, const std::string& time) {
  std::string l;
  if (!time.empty()) l += "#SBATCH --time=" + time + "\n";
  if (!s.mem.empty()) l += "#SBATCH --mem=" + s.mem + "\n";
  if (!s.partition.empty()) l += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.account.empty()) l += "#SBATCH --account=" + s.account + "\n";
  for (const auto& d : s.directives) l += "#SBATCH " + d + "\n";
  return l;
}

// A job array over one job list. Slurm sends TERM to this script `signal_lead_s` before the
// limit; it passes it to hopper (a run checkpoints, a fill just stops: it is not
// checkpointed), and on hopper's exit code for that, 130, requeues the task, which then
// resumes (the line adds --resume). A counter per task caps the requeues.
std::string array_job(const char* name, const char* list, std::size_t n, const SweepOptions& o,
                      const SlurmSettings& s, const std::string& time, const std::string& exe) {
  return fmt::format(
      "#!/usr/bin/env bash\n"
      "#SBATCH --job-name=hopper-{0}\n"
      "#SBATCH --array=1-{1}\n"
      "#SBATCH --cpus-per-task={2}\n"
      "#SBATCH --output=slurm-{0}-%A_%a.out\n"
      "#SBATCH --open-mode=append\n"
      "#SBATCH --requeue\n"
      "#SBATCH --signal=B:TERM@{3}\n"
      "{4}"
      "# One line of {5} per array task, in the sweep's folder (HOPPER_WORK, set by submit.sh).\n"
      "set -uo pipefail\n"
      "cd \"${{HOPPER_WORK:-$SLURM_SUBMIT_DIR}}\" || exit 1\n"
      "export HOPPER=${{HOPPER:-{6}}}\n"
      "task=${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}\n"
      "line=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" {5})\n"
      "child='' term=0\n"
      "trap 'term=1; kill -TERM \"$child\" 2> /dev/null' TERM  # the time limit is near: hopper checkpoints\n"
      "bash -c \"$line\" &\n"
      "child=$!\n"
      "[ \"$term\" = 1 ] && kill -TERM \"$child\"\n"
      "wait \"$child\"; rc=$?\n"
      "[ \"$term\" = 1 ] && {{ wait \"$child\"; rc=$?; }}  # the first wait ended at the signal, not with hopper\n"
      "if [ \"$rc\" = 130 ]; then  # stopped by the signal, its checkpoint written\n"
      "  mkdir -p requeues; n=$(($(cat \"requeues/$task\" 2> /dev/null || echo 0) + 1))\n"
      "  if [ \"$n\" -le {7} ]; then\n"
      "    echo \"$n\" > \"requeues/$task\"\n"
      "    echo \"hopper-{0} $task: stopped at its time limit: requeued ($n of at most {7}), it resumes\"\n"
      "    scontrol requeue \"$task\" && exit 0\n"
      "    echo \"hopper-{0} $task: scontrol requeue failed\" >&2\n"
      "  else\n"
      "    echo \"hopper-{0} $task: stopped at its time limit again after {7} requeues: not requeued (slurm.max_requeues)\" >&2\n"
      "  fi\n"
      "fi\n"
      "exit \"$rc\"\n",
      name, n, o.threads, s.signal_lead_s, site_lines(s, time), list, quote(exe), s.max_requeues);
}

}  // namespace

std::string emit_parallel(const SweepFile& f, const SweepOptions& o) {
  const std::string exe = exe_path(o);
  write_inputs(f, o.out_dir);
  const SweepPlan plan = work_plan(f, o);
  write_job_lists(o, plan);
  write_script(o.out_dir + "/run_parallel.sh",
               fmt::format("#!/usr/bin/env bash\n"
                           "# GNU parallel: the piles, then the runs, then the merged table. On many hosts sharing this\n"
                           "# folder at one path: PARALLEL_OPTS='--sshloginfile hosts.txt' bash run_parallel.sh\n"
                           "set -euo pipefail\n"
                           "{0}"
                           "jobs=${{JOBS:-{1}}}\n"
                           "par=(parallel --will-cite --wd \"$HOPPER_WORK\" --env HOPPER)\n"
                           "\"${{par[@]}}\" ${{PARALLEL_OPTS:-}} --halt now,fail=1 -j \"$jobs\" < piles.jobs\n"
                           "\"${{par[@]}}\" ${{PARALLEL_OPTS:-}} -j \"$jobs\" < runs.jobs || true  # failed runs are listed by the merge\n"
                           "{2}\n",
                           work_prologue(exe), std::max(1, o.jobs), merge_line(f)));
  return fmt::format("written: {0}/piles.jobs ({1} piles), {0}/runs.jobs ({2} runs, longest first by estimated cost), {0}/run_parallel.sh, {0}/input/\n"
                     "run:     bash {0}/run_parallel.sh   (JOBS=N for N at once; the folder may be moved first)\n",
                     o.out_dir, plan.piles.size(), plan.commands.size());
}

std::string emit_slurm(const SweepFile& f, const SweepOptions& o) {
  const std::string exe = exe_path(o);
  const SlurmSettings& s = f.slurm;
  write_inputs(f, o.out_dir);
  const SweepPlan plan = work_plan(f, o);
  write_job_lists(o, plan);
  if (!plan.piles.empty())
    write_script(o.out_dir + "/piles.sbatch", array_job("piles", "piles.jobs", plan.piles.size(), o, s,
                                                        s.pile_time.empty() ? s.time : s.pile_time, exe));
  write_script(o.out_dir + "/runs.sbatch", array_job("runs", "runs.jobs", plan.commands.size(), o, s, s.time, exe));
  // The merge reads the results: minutes at most, asked for only where times are asked for.
  const bool timed = !s.time.empty() || !s.pile_time.empty();
  write_script(o.out_dir + "/merge.sbatch", fmt::format("#!/usr/bin/env bash\n"
                                                        "#SBATCH --job-name=hopper-merge\n"
                                                        "#SBATCH --output=slurm-merge-%j.out\n"
                                                        "{0}"
                                                        "set -euo pipefail\n"
                                                        "cd \"${{HOPPER_WORK:-$SLURM_SUBMIT_DIR}}\"\n"
                                                        "export HOPPER=${{HOPPER:-{1}}}\n"
                                                        "{2}\n",
                                                        site_lines(s, timed ? "10" : ""), quote(exe), merge_line(f)));
  std::string submit = fmt::format("#!/usr/bin/env bash\n"
                                   "# Submits the sweep: the runs start when every pile is made, the merge when every run "
                                   "has ended.\nset -euo pipefail\n{}"
                                   "sb=(sbatch --parsable --chdir=\"$HOPPER_WORK\" --export=ALL)\n",
                                   work_prologue(exe));
  if (!plan.piles.empty())
    // --kill-on-invalid-dep: a failed pile job cancels the runs (Slurm's default leaves them pending
    // forever, DependencyNeverSatisfied, and the merge with them); the merge then lists them as not run.
    submit += "p=$(\"${sb[@]}\" piles.sbatch)\n"
              "r=$(\"${sb[@]}\" --kill-on-invalid-dep=yes --dependency=afterok:${p%%;*} runs.sbatch)\n";
  else
    submit += "r=$(\"${sb[@]}\" runs.sbatch)\n";
  submit += "m=$(\"${sb[@]}\" --dependency=afterany:${r%%;*} merge.sbatch)\n"
            "echo \"submitted in $HOPPER_WORK:" +
            std::string(plan.piles.empty() ? "" : " piles ${p%%;*},") + " runs ${r%%;*}, merge ${m%%;*}\"\n";
  write_script(o.out_dir + "/submit.sh", submit);
  return fmt::format("written: {0}/runs.sbatch (array of {1}, longest first by estimated cost){2}, {0}/merge.sbatch, {0}/submit.sh, {0}/input/\n"
                     "submit:  bash {0}/submit.sh   (the folder may be copied anywhere first; HOPPER=path for another binary)\n",
                     o.out_dir, plan.commands.size(),
                     plan.piles.empty() ? "" : fmt::format(", {}/piles.sbatch (array of {})", o.out_dir, plan.piles.size()));
}

}  // namespace hopper
