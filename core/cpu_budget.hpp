// How many CPUs this process may really use, and the OpenMP set-up that follows from it.
// nproc / hardware_concurrency() count the node's CPUs; a container or batch job may get
// fewer, through its affinity mask or a cgroup CPU quota. More OpenMP threads than that
// only cost: each parallel region ends in a barrier that waits for a descheduled thread
// (issue 22: --threads 3 on a 2-CPU quota ran 100x slower than one thread).
#pragma once
#include <string>
#include <string_view>

namespace hopper {

// CPUs granted by a cgroup v2 cpu.max line: "max 100000" -> 0 (no limit),
// "150000 100000" -> 2 (a fraction of a CPU still needs a thread: ceil). -1: unparsable.
int cpus_from_cpu_max(std::string_view cpu_max);

// The same for cgroup v1 cpu.cfs_quota_us / cpu.cfs_period_us: quota -1 -> 0 (no limit).
int cpus_from_cfs(long long quota_us, long long period_us);

// The tightest CPU quota on this process's cgroup and its ancestors (v2 cpu.max, else v1
// cpu.cfs_quota_us), 0 when there is none. `root` prefixes /proc/self/cgroup and
// /sys/fs/cgroup, so that tests can fake them.
int cgroup_cpu_limit(const std::string& root = "");

// CPUs in the calling thread's affinity mask (sched_getaffinity), at least 1.
int affinity_cpus();

struct CpuBudget {
  int affinity = 1;  // CPUs in the affinity mask
  int quota = 0;     // CPUs the cgroup quota grants, 0: no quota
  int usable() const { return quota > 0 && quota < affinity ? quota : affinity; }
};
CpuBudget cpu_budget(const std::string& root = "");

// `requested` threads, lowered to what `budget` allows; when lowered, `note` (if given)
// gets one line saying so and why.
int usable_threads(int requested, const CpuBudget& budget, std::string* note = nullptr);

// Threads per run when `jobs` runs go at once: lowered so that jobs x threads fits the
// usable CPUs (at least 1 each); `note` gets one line when lowered, or when the jobs alone
// exceed the CPUs (single-threaded processes share cores without barrier waits, so their
// count stands, but more of them than CPUs buys nothing).
int threads_per_job(int jobs, int threads, const CpuBudget& budget, std::string* note = nullptr);

// OpenMP threads that wait at a barrier spin only briefly, then sleep: libgomp's default
// (300,000 spins) loses 400-650 us per region when another process holds the partner's core,
// a sleep at once (passive) costs 17 % of the 2-thread rate on a quiet machine, 300 spins
// keep 2 threads at 1.41x one thread quiet and cost 8-9 % against passive with busy
// processes beside (bench/REPORT.md, "Waiting between regions"). libgomp reads
// GOMP_SPINCOUNT / OMP_WAIT_POLICY once, in a constructor that runs before main(), so
// setenv() in main is too late: when the user has set neither, this sets GOMP_SPINCOUNT=300
// and re-executes the program (/proc/self/exe, same pid, argv and other environment).
// Returns only if it did not re-execute.
inline constexpr const char* kOmpSpinCount = "300";
void exec_with_bounded_omp_spin(char** argv);

}  // namespace hopper
