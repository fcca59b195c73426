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
#include <thread>

#include "core/scene_reader.hpp"
#include "io/results_json.hpp"
#include "run/run.hpp"
#include "run/state_files.hpp"

extern char** environ;

namespace hopper {
namespace fs = std::filesystem;
namespace {

struct Job {
  std::vector<std::string> args;
  std::string log;
  std::size_t row = 0;  // index into the runs, or SIZE_MAX for a pile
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

// Runs the jobs, `jobs` at a time; calls done(job, exit code) as each ends.
template <class Done>
void run_jobs(const SweepOptions& o, const std::string& exe, std::vector<Job>& jobs, const char* what, Done done) {
  std::size_t next = 0, finished = 0;
  std::vector<Job*> running;
  double spent = 0;
  auto last_print = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  const bool tty = isatty(2);
  while (finished < jobs.size()) {
    const bool stopping = o.stop && *o.stop;
    while (!stopping && next < jobs.size() && running.size() < std::size_t(std::max(1, o.jobs))) {
      jobs[next].start = std::chrono::steady_clock::now();
      jobs[next].pid = spawn(exe, jobs[next]);
      running.push_back(&jobs[next++]);
    }
    if (stopping && next < jobs.size()) finished += jobs.size() - next, next = jobs.size();
    for (std::size_t k = 0; k < running.size();) {
      int status = 0;
      const pid_t r = waitpid(running[k]->pid, &status, WNOHANG);
      if (r == 0) {
        ++k;
        continue;
      }
      const int code = r < 0 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      spent += std::chrono::duration<double>(std::chrono::steady_clock::now() - running[k]->start).count();
      done(*running[k], code);
      running.erase(running.begin() + std::ptrdiff_t(k));
      ++finished;
    }
    if (stopping)
      for (Job* j : running) kill(j->pid, SIGINT);  // each checkpoints and stops
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && now - last_print > std::chrono::milliseconds(tty ? 500 : 60000)) {
      last_print = now;
      const std::size_t left = jobs.size() - finished - running.size();
      const double per = finished ? spent / double(finished) : 0;
      const std::string eta =
          finished ? fmt::format(", ETA {:.0f} s", per * double(left + running.size()) / std::max(1, o.jobs)) : "";
      fmt::print(stderr, "{}sweep {}: {} done, {} running, {} left{}{}", tty ? "\r\033[K" : "", what, finished,
                 running.size(), left, eta, tty ? "" : "\n");
    }
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (o.progress && tty) fmt::print(stderr, "\n");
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
  std::map<std::string, SweepRow> piles;  // pile path -> a row that makes it
  for (std::size_t k = 0; k < rows.size(); ++k) {
    auto ov = o.base;
    ov.insert(ov.end(), rows[k].overrides.begin(), rows[k].overrides.end());
    const Scene s = read_scene(o.scene_path, ov);  // every row is valid before anything runs
    SweepRun& r = plan.runs[k];
    r.row = rows[k];
    r.dir = o.out_dir + "/" + rows[k].name;
    if (rows[k].pile.empty() && s.kind == SceneKind::hopper) {
      r.row.pile = shared_pile_path(o, rows[k]);
      piles.emplace(r.row.pile, rows[k]);
    }
    SweepCommand c{common_args(o, r.row), r.dir, k};
    c.args.insert(c.args.begin(), "run");
    c.args.insert(c.args.end(), {"--out", r.dir});
    if (!r.row.pile.empty()) c.args.insert(c.args.end(), {"--pile", r.row.pile});
    if (r.row.pile_any_fill) c.args.push_back("--pile-any-fill");
    if (!r.row.snapshots) c.args.push_back("--no-snapshots");
    plan.commands.push_back(c);
  }
  for (const auto& [path, row] : piles) {
    const std::string dir = fs::path(path).parent_path().string();
    SweepCommand c{common_args(o, row), dir};
    c.args.insert(c.args.begin(), "fill");
    c.args.insert(c.args.end(), {"--out", dir});
    plan.piles.push_back(c);
  }
  return plan;
}

std::vector<SweepRun> run_sweep(const SweepOptions& o, const std::vector<SweepRow>& rows) {
  const std::string exe = o.exe.empty() ? fs::read_symlink("/proc/self/exe").string() : o.exe;
  SweepPlan plan = plan_sweep(o, rows);
  std::vector<SweepRun>& runs = plan.runs;
  // Piles first: one `hopper fill` per fill, kept for the next sweep.
  std::vector<Job> jobs;
  for (const auto& c : plan.piles) {
    if (fs::exists(c.dir + "/pile.bin")) continue;
    fs::create_directories(c.dir);
    jobs.push_back({c.args, c.dir + "/log.txt", SIZE_MAX});
  }
  std::string pile_errors;
  run_jobs(o, exe, jobs, "piles", [&](const Job& j, int code) {
    if (code != 0) pile_errors += fmt::format("{} (exit {}):\n{}", j.log, code, tail_of(j.log, 3));
  });
  if (o.stop && *o.stop) throw Interrupted("sweep interrupted while making piles; run it again to continue");

  jobs.clear();
  for (const auto& c : plan.commands) {
    SweepRun& r = runs[c.row];
    if (fs::exists(r.dir + "/results.json")) {
      try {
        r.results = read_results(r.dir + "/results.json");
        r.ok = r.reused = true, r.exit_code = 0;
        continue;
      } catch (const InputError&) {  // a damaged result: run again
      }
    }
    if (!r.row.pile.empty() && !fs::exists(r.row.pile)) {
      r.error = "its pile was not made: " + pile_errors;
      continue;
    }
    fs::create_directories(r.dir);
    Job j{c.args, r.dir + "/log.txt", c.row};
    if (fs::exists(r.dir + "/checkpoint.bin")) j.args.push_back("--resume");
    jobs.push_back(j);
  }
  run_jobs(o, exe, jobs, "runs", [&](const Job& j, int code) {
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
  });
  if (o.stop && *o.stop) throw Interrupted("sweep interrupted; runs stopped with checkpoints: run it again to resume");
  return runs;
}

}  // namespace hopper
