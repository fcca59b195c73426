#include "cpu_budget.hpp"

#include <fmt/format.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace hopper {
namespace {

bool read_first_line(const std::string& path, std::string& line) {
  std::ifstream in(path);
  return in && std::getline(in, line);
}

bool parse_ll(std::string_view s, long long& v) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.remove_suffix(1);
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

// "/a/b" -> {"/a/b", "/a", ""}: a cgroup and its ancestors, each limiting the ones below.
std::vector<std::string> self_and_ancestors(std::string path) {
  std::vector<std::string> out;
  while (!path.empty() && path.back() == '/') path.pop_back();
  for (;;) {
    out.push_back(path);
    const auto slash = path.rfind('/');
    if (path.empty() || slash == std::string::npos) break;
    path.resize(slash);
  }
  return out;
}

// The lowest positive limit over the cgroup's folder and its ancestors under `mount`.
template <class Limit>
int tightest(const std::string& mount, const std::string& cgroup, Limit limit) {
  int best = 0;
  auto take = [&](int n) {
    if (n > 0 && (best == 0 || n < best)) best = n;
  };
  for (const auto& c : self_and_ancestors(cgroup)) take(limit(mount + c));
  take(limit(mount));  // in a cgroup namespace the path may not exist below the mount
  return best;
}

}  // namespace

int cpus_from_cpu_max(std::string_view cpu_max) {
  while (!cpu_max.empty() && (cpu_max.back() == '\n' || cpu_max.back() == ' ')) cpu_max.remove_suffix(1);
  const auto space = cpu_max.find(' ');
  const std::string_view quota = cpu_max.substr(0, space);
  long long period = 100000;  // the kernel's default when the line gives only the quota
  if (space != std::string_view::npos && !parse_ll(cpu_max.substr(space + 1), period)) return -1;
  if (quota == "max") return period > 0 ? 0 : -1;
  long long q = 0;
  if (!parse_ll(quota, q)) return -1;
  return cpus_from_cfs(q, period);
}

int cpus_from_cfs(long long quota_us, long long period_us) {
  if (quota_us < 0) return 0;  // -1: unlimited
  if (quota_us == 0 || period_us <= 0) return -1;
  return int(std::min<long long>((quota_us + period_us - 1) / period_us, 1 << 20));
}

int cgroup_cpu_limit(const std::string& root) {
  // /proc/self/cgroup: "0::/path" (v2) and "N:cpu,cpuacct:/path" (v1) lines.
  std::ifstream in(root + "/proc/self/cgroup");
  std::string v2, v1;
  bool has_v2 = false, has_v1 = false;
  for (std::string line; std::getline(in, line);) {
    const auto a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (line.compare(0, a, "0") == 0 && controllers.empty()) v2 = path, has_v2 = true;
    std::stringstream list(controllers);
    for (std::string c; std::getline(list, c, ',');)
      if (c == "cpu") v1 = path, has_v1 = true;
  }
  const std::string fs = root + "/sys/fs/cgroup";
  int best = 0;
  auto take = [&](int n) {
    if (n > 0 && (best == 0 || n < best)) best = n;
  };
  if (has_v2 || !has_v1)
    take(tightest(fs, has_v2 ? v2 : "", [](const std::string& dir) {
      std::string line;
      return read_first_line(dir + "/cpu.max", line) ? cpus_from_cpu_max(line) : 0;
    }));
  for (const char* mount : {"/cpu", "/cpu,cpuacct"})
    take(tightest(fs + mount, v1, [](const std::string& dir) {
      std::string q, p;
      long long quota = 0, period = 0;
      if (!read_first_line(dir + "/cpu.cfs_quota_us", q) || !read_first_line(dir + "/cpu.cfs_period_us", p) ||
          !parse_ll(q, quota) || !parse_ll(p, period))
        return 0;
      return cpus_from_cfs(quota, period);
    }));
  return best;
}

int affinity_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return int(std::max(1u, std::thread::hardware_concurrency()));  // more CPUs than cpu_set_t holds
}

CpuBudget cpu_budget(const std::string& root) {
  CpuBudget b;
  b.affinity = affinity_cpus();
  b.quota = cgroup_cpu_limit(root);
  return b;
}

int usable_threads(int requested, const CpuBudget& budget, std::string* note) {
  const int n = budget.usable();
  if (requested <= n) return requested;
  if (note) {
    const std::string why = budget.quota > 0 && budget.quota < budget.affinity
                                ? fmt::format("the cgroup CPU quota grants {} CPU(s)", budget.quota)
                                : fmt::format("the CPU affinity mask holds {} CPU(s)", budget.affinity);
    *note = fmt::format("hopper: --threads {} lowered to {}: {} (more threads only wait on each other)", requested,
                        n, why);
  }
  return n;
}

int threads_per_job(int jobs, int threads, const CpuBudget& budget, std::string* note) {
  const int n = budget.usable();
  jobs = std::max(jobs, 1);
  const int fit = std::max(1, std::min(threads, n / jobs));
  if (note) {
    note->clear();
    if (fit < threads)
      *note = fmt::format("hopper: --threads {} per run lowered to {}: {} runs at once on {} usable CPU(s)", threads,
                          fit, jobs, n);
    else if (jobs > n)
      *note = fmt::format("hopper: {} runs at once on {} usable CPU(s): they share the cores (no faster than {})",
                          jobs, n, n);
  }
  return fit;
}

void exec_with_bounded_omp_spin(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;  // the user's choice stands
  if (setenv("GOMP_SPINCOUNT", kOmpSpinCount, 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GOMP_SPINCOUNT");  // no /proc: run on with libgomp's default
}

}  // namespace hopper
