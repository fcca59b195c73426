#include "study/sweep.hpp"

#include <fmt/format.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "core/scene_reader.hpp"
#include "io/results_json.hpp"
#include "run/derived.hpp"
#include "run/run.hpp"
#include "run/state_files.hpp"
#include "study/sweep_order.hpp"

extern char** environ;

namespace hopper {
namespace fs = std::filesystem;
namespace {

struct Job {
  std::vector<std::string> args;
  std::string log;
  std::size_t row = kNoJob;    // index into the runs; kNoJob for a pile
  double cost = 0;             // estimated particle-steps, for the order and the ETA
  std::size_t needs = kNoJob;  // index into the jobs: the pile it starts from, made in this sweep
  pid_t pid = -1;
  std::chrono::steady_clock::time_point start{};
};

pid_t spawn(const std::string& exe, const Job& j) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, j.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  std::vector<std::string> all = {exe};
  all.insert(all.end(), j.args.begin(), j.args.end());
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error(fmt::format("sweep: cannot start {}: {}", exe, std::strerror(rc)));
  return pid;
}

std::string tail_of(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string t;
  for (std::size_t k = all.size() > lines ? all.size() - lines : 0; k < all.size(); ++k) t += all[k] + "\n";
  return t;
}

std::vector<std::string> common_args(const SweepOptions& o, const SweepRow& r) {
  std::vector<std::string> a = {o.scene_path};
  for (const auto& v : o.base) a.push_back("--set"), a.push_back(v);
  for (const auto& v : r.overrides) a.push_back("--set"), a.push_back(v);
  a.insert(a.end(), {"--engine", r.engine, "--threads", std::to_string(o.threads), "--quiet"});
  return a;
}

// Runs the jobs, `jobs` at a time, in schedule_order (sweep_order.hpp): whenever a slot is
// free, the first job of the order whose pile is made. Calls done(job, exit code) as each
// ends, and skipped(job, its pile's job) for a job whose pile failed (never started).
template <class Done, class Skipped>
void run_jobs(const SweepOptions& o, const std::string& exe, std::vector<Job>& jobs, Done done, Skipped skipped) {
  const std::size_t n = jobs.size();
  std::vector<ScheduledJob> sched(n);
  for (std::size_t k = 0; k < n; ++k) sched[k] = {jobs[k].cost, jobs[k].needs};
  const std::vector<std::size_t> order = schedule_order(sched);
  std::vector<bool> started(n, false), finished(n, false);
  std::size_t n_finished = 0;
  std::vector<std::size_t> running;
  double spent = 0, cost_done = 0, cost_left = 0;  // the ETA: wall seconds per estimated particle-step
  for (const Job& j : jobs) cost_left += j.cost;
  auto last_print = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  const bool tty = isatty(2);
  const auto close = [&](std::size_t k) { started[k] = finished[k] = true, ++n_finished, cost_left -= jobs[k].cost; };
  while (n_finished < n) {
    const bool stopping = o.stop && *o.stop;
    if (stopping) {
      for (std::size_t k = 0; k < n; ++k)
        if (!started[k]) close(k);  // not run: left for the next sweep
    } else {
      while (running.size() < std::size_t(std::max(1, o.jobs))) {
        const std::size_t k = next_ready(order, sched, started, finished);
        if (k == kNoJob) break;
        started[k] = true;
        jobs[k].start = std::chrono::steady_clock::now();
        jobs[k].pid = spawn(exe, jobs[k]);
        running.push_back(k);
      }
    }
    for (std::size_t i = 0; i < running.size();) {
      const std::size_t k = running[i];
      int status = 0;
      const pid_t r = waitpid(jobs[k].pid, &status, WNOHANG);
      if (r == 0) {
        ++i;
        continue;
      }
      const int code = r < 0 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      spent += std::chrono::duration<double>(std::chrono::steady_clock::now() - jobs[k].start).count();
      cost_done += jobs[k].cost;
      close(k);
      done(jobs[k], code);
      if (code != 0)
        for (std::size_t w = 0; w < n; ++w)
          if (jobs[w].needs == k && !started[w]) close(w), skipped(jobs[w], jobs[k]);
      running.erase(running.begin() + std::ptrdiff_t(i));
    }
    if (stopping)
      for (const std::size_t k : running) kill(jobs[k].pid, SIGINT);  // each checkpoints and stops
    if (running.empty() && n_finished < n && !stopping && next_ready(order, sched, started, finished) == kNoJob)
      throw std::logic_error("sweep: jobs wait for a pile that is not among the jobs");
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && now - last_print > std::chrono::milliseconds(tty ? 500 : 60000)) {
      last_print = now;
      const std::size_t left = n - n_finished - running.size();
      const std::string eta =
          cost_done > 0 ? fmt::format(", ETA {:.0f} s", spent / cost_done * cost_left / std::max(1, o.jobs)) : "";
      fmt::print(stderr, "{}sweep: {} done, {} running, {} left{}{}", tty ? "\r\033[K" : "", n_finished,
                 running.size(), left, eta, tty ? "" : "\n");
    }
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (o.progress && tty) fmt::print(stderr, "\n");
}

// The plan's piles and runs in schedule_order: piles needed by the costliest runs first,
// runs longest first. The local runner and the emitted job lists (sweep_emit.cpp) share it.
void order_plan(SweepPlan& plan) {
  const std::size_t np = plan.piles.size();
  std::map<std::string, std::size_t> pile_of;  // pile.bin path -> index in plan.piles
  for (std::size_t p = 0; p < np; ++p) pile_of[plan.piles[p].dir + "/pile.bin"] = p;
  std::vector<ScheduledJob> jobs;
  for (const auto& c : plan.piles) jobs.push_back({c.cost});
  for (const auto& c : plan.commands) {
    const auto it = pile_of.find(plan.runs[c.row].row.pile);
    jobs.push_back({c.cost, it == pile_of.end() ? kNoJob : it->second});
  }
  std::vector<SweepCommand> piles, commands;
  for (const std::size_t k : schedule_order(jobs))
    (k < np ? piles : commands).push_back(k < np ? plan.piles[k] : plan.commands[k - np]);
  plan.piles = std::move(piles), plan.commands = std::move(commands);
}

}  // namespace

std::string shared_pile_path(const SweepOptions& o, const SweepRow& r) {
  auto ov = o.base;
  ov.insert(ov.end(), r.overrides.begin(), r.overrides.end());
  const Scene s = read_scene(o.scene_path, ov);
  return fmt::format("{}/piles/{}-{}/pile.bin", o.out_dir, r.engine, fill_hash(s, r.engine).substr(0, 12));
}

SweepPlan plan_sweep(const SweepOptions& o, const std::vector<SweepRow>& rows) {
  SweepPlan plan;
  plan.runs.resize(rows.size());
  std::map<std::string, std::pair<SweepRow, double>> piles;  // pile path -> a row that makes it, its cost
  for (std::size_t k = 0; k < rows.size(); ++k) {
    auto ov = o.base;
    ov.insert(ov.end(), rows[k].overrides.begin(), rows[k].overrides.end());
    const Scene s = read_scene(o.scene_path, ov);  // every row is valid before anything runs
    const CostEstimate cost = estimated_cost(s, rows[k].engine);
    SweepRun& r = plan.runs[k];
    r.row = rows[k];
    r.dir = o.out_dir + "/" + rows[k].name;
    if (rows[k].pile.empty() && s.kind == SceneKind::hopper) {
      r.row.pile = shared_pile_path(o, rows[k]);
      piles.emplace(r.row.pile, std::make_pair(rows[k], cost.fill_particle_steps()));
    }
    // From a pile the run skips pour and settle.
    SweepCommand c{common_args(o, r.row), r.dir, k,
                   r.row.pile.empty() ? cost.particle_steps() : cost.after_fill_particle_steps()};
    c.args.insert(c.args.begin(), "run");
    c.args.insert(c.args.end(), {"--out", r.dir});
    if (!r.row.pile.empty()) c.args.insert(c.args.end(), {"--pile", r.row.pile});
    if (r.row.pile_any_fill) c.args.push_back("--pile-any-fill");
    if (!r.row.snapshots) c.args.push_back("--no-snapshots");
    plan.commands.push_back(c);
  }
  for (const auto& [path, row_cost] : piles) {
    const std::string dir = fs::path(path).parent_path().string();
    SweepCommand c{common_args(o, row_cost.first), dir, 0, row_cost.second};
    c.args.insert(c.args.begin(), "fill");
    c.args.insert(c.args.end(), {"--out", dir});
    plan.piles.push_back(c);
  }
  order_plan(plan);
  return plan;
}

std::vector<SweepRun> run_sweep(const SweepOptions& o, const std::vector<SweepRow>& rows) {
  const std::string exe = o.exe.empty() ? fs::read_symlink("/proc/self/exe").string() : o.exe;
  SweepPlan plan = plan_sweep(o, rows);
  std::vector<SweepRun>& runs = plan.runs;
  // One list: the piles not yet made that unfinished runs need (one `hopper fill` per fill,
  // kept for the next sweep), then those runs, each waiting for its pile when that is made
  // here. A finished run is reused (a damaged result runs again) and needs no pile: the piles
  // of a finished sweep may be deleted to save disk, and runs copied in need none.
  std::set<std::string> piles_needed;
  for (const auto& c : plan.commands) {
    SweepRun& r = runs[c.row];
    if (fs::exists(r.dir + "/results.json")) {
      try {
        r.results = read_results(r.dir + "/results.json");
        r.ok = r.reused = true, r.exit_code = 0;
        continue;
      } catch (const InputError&) {
      }
    }
    piles_needed.insert(r.row.pile);
  }
  std::vector<Job> jobs;
  std::map<std::string, std::size_t> pile_job;  // pile.bin path -> its job
  for (const auto& c : plan.piles) {
    if (fs::exists(c.dir + "/pile.bin") || !piles_needed.count(c.dir + "/pile.bin")) continue;
    fs::create_directories(c.dir);
    pile_job[c.dir + "/pile.bin"] = jobs.size();
    jobs.push_back({c.args, c.dir + "/log.txt", kNoJob, c.cost});
  }
  for (const auto& c : plan.commands) {
    SweepRun& r = runs[c.row];
    if (r.reused) continue;
    const auto made_here = pile_job.find(r.row.pile);
    if (!r.row.pile.empty() && made_here == pile_job.end() && !fs::exists(r.row.pile)) {
      r.error = "its pile does not exist: " + r.row.pile;
      continue;
    }
    fs::create_directories(r.dir);
    Job j{c.args, r.dir + "/log.txt", c.row, c.cost, made_here == pile_job.end() ? kNoJob : made_here->second};
    if (fs::exists(r.dir + "/checkpoint.bin")) j.args.push_back("--resume");
    jobs.push_back(j);
  }
  if (o.progress) fmt::print(stderr, "sweep {}\n", kScheduleOrderText);
  run_jobs(
      o, exe, jobs,
      [&](const Job& j, int code) {
        if (j.row == kNoJob) return;  // a pile: its runs learn of a failure through `skipped`
        SweepRun& r = runs[j.row];
        r.exit_code = code;
        r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - j.start).count();
        if (code == 0) {
          try {
            r.results = read_results(r.dir + "/results.json");
            r.ok = true;
          } catch (const InputError& e) {
            r.error = e.what();
          }
        } else {
          r.error = tail_of(j.log, 3);
        }
      },
      [&](const Job& j, const Job& pile) {
        runs[j.row].error = fmt::format("its pile was not made: {}:\n{}", pile.log, tail_of(pile.log, 3));
      });
  if (o.stop && *o.stop) throw Interrupted("sweep interrupted; runs stopped with checkpoints: run it again to resume");
  return runs;
}

}  // namespace hopper
