// The CPUs a process may use (core/cpu_budget): cgroup quota strings, a faked /proc + /sys
// tree for the cgroup lookup, the affinity mask, and the lowering of a --threads request.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/cpu_budget.hpp"

using namespace hopper;
namespace fs = std::filesystem;

TEST(CpuBudget, CpuMaxStrings) {
  EXPECT_EQ(cpus_from_cpu_max("max 100000"), 0);  // no quota
  EXPECT_EQ(cpus_from_cpu_max("max 100000\n"), 0);
  EXPECT_EQ(cpus_from_cpu_max("150000 100000"), 2);  // 1.5 CPUs still need 2 threads
  EXPECT_EQ(cpus_from_cpu_max("200000 100000\n"), 2);
  EXPECT_EQ(cpus_from_cpu_max("50000 100000"), 1);
  EXPECT_EQ(cpus_from_cpu_max("400000 50000"), 8);
  EXPECT_EQ(cpus_from_cpu_max("300000"), 3);  // period omitted: the kernel's 100000
  EXPECT_EQ(cpus_from_cpu_max(""), -1);
  EXPECT_EQ(cpus_from_cpu_max("lots 100000"), -1);
  EXPECT_EQ(cpus_from_cpu_max("100000 0"), -1);
}

TEST(CpuBudget, CfsQuota) {
  EXPECT_EQ(cpus_from_cfs(-1, 100000), 0);
  EXPECT_EQ(cpus_from_cfs(100000, 100000), 1);
  EXPECT_EQ(cpus_from_cfs(100001, 100000), 2);
  EXPECT_EQ(cpus_from_cfs(250000, 100000), 3);
}

namespace {
struct FakeRoot {
  fs::path root = fs::temp_directory_path() / ("cpu_budget_" + std::to_string(getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  FakeRoot() { fs::remove_all(root); }
  ~FakeRoot() { fs::remove_all(root); }
  void write(const std::string& rel, const std::string& text) const {
    fs::create_directories((root / rel).parent_path());
    std::ofstream(root / rel) << text;
  }
};
}  // namespace

TEST(CpuBudget, CgroupV2QuotaOfTheProcessGroupAndItsAncestors) {
  FakeRoot f;
  f.write("proc/self/cgroup", "0::/job/step\n");
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 0);  // no cpu.max anywhere: no quota
  f.write("sys/fs/cgroup/job/step/cpu.max", "max 100000\n");
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 0);
  f.write("sys/fs/cgroup/job/cpu.max", "150000 100000\n");  // the parent limits its children
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 2);
  f.write("sys/fs/cgroup/job/step/cpu.max", "100000 100000\n");  // the tightest wins
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 1);
}

TEST(CpuBudget, CgroupV2NamespacedRoot) {
  // In a container the process's cgroup is "/" and the quota sits at the mount itself.
  FakeRoot f;
  f.write("proc/self/cgroup", "0::/\n");
  f.write("sys/fs/cgroup/cpu.max", "150000 100000\n");
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 2);
}

TEST(CpuBudget, CgroupV1CfsQuota) {
  FakeRoot f;
  f.write("proc/self/cgroup", "4:memory:/x\n1:cpu,cpuacct:/docker/abc\n0::/\n");
  f.write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_quota_us", "-1\n");
  f.write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 0);
  f.write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_quota_us", "300000\n");
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 3);
  f.write("sys/fs/cgroup/cpu,cpuacct/docker/cpu.cfs_quota_us", "50000\n");  // the parent's, tighter
  f.write("sys/fs/cgroup/cpu,cpuacct/docker/cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 1);
}

TEST(CpuBudget, NoCgroupFilesMeansNoQuota) {
  FakeRoot f;
  EXPECT_EQ(cgroup_cpu_limit(f.root.string()), 0);
}

TEST(CpuBudget, AffinityMaskIsCounted) {
  cpu_set_t all;
  ASSERT_EQ(sched_getaffinity(0, sizeof all, &all), 0);
  int first = 0;
  while (!CPU_ISSET(first, &all)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);  // this thread only
  const int pinned = affinity_cpus();
  ASSERT_EQ(sched_setaffinity(0, sizeof all, &all), 0);
  EXPECT_EQ(pinned, 1);
  EXPECT_EQ(affinity_cpus(), CPU_COUNT(&all));
}

TEST(CpuBudget, ThreadRequestIsLoweredToTheBudgetWithANote) {
  std::string note;
  EXPECT_EQ(usable_threads(3, CpuBudget{2, 0}, &note), 2);
  EXPECT_NE(note.find("--threads 3 lowered to 2"), std::string::npos) << note;
  EXPECT_NE(note.find("affinity"), std::string::npos) << note;
  note.clear();
  EXPECT_EQ(usable_threads(8, CpuBudget{16, 2}, &note), 2);  // the quota binds, not the node's 16
  EXPECT_NE(note.find("quota grants 2"), std::string::npos) << note;
  note.clear();
  EXPECT_EQ(usable_threads(2, CpuBudget{16, 2}, &note), 2);  // within the budget: untouched, silent
  EXPECT_EQ(usable_threads(1, CpuBudget{1, 0}, &note), 1);
  EXPECT_TRUE(note.empty()) << note;
  EXPECT_EQ((CpuBudget{4, 8}.usable()), 4);  // a quota above the mask does not add CPUs
}

TEST(CpuBudget, SweepThreadsTimesJobsFitTheBudget) {
  std::string note;
  EXPECT_EQ(threads_per_job(2, 2, CpuBudget{2, 0}, &note), 1);  // 2 runs x 2 threads on 2 CPUs
  EXPECT_NE(note.find("--threads 2 per run lowered to 1: 2 runs at once on 2"), std::string::npos) << note;
  EXPECT_EQ(threads_per_job(2, 4, CpuBudget{16, 8}, &note), 4);  // 8 of the quota's 8: untouched, silent
  EXPECT_TRUE(note.empty()) << note;
  EXPECT_EQ(threads_per_job(3, 4, CpuBudget{16, 8}, &note), 2);  // floor(8 / 3)
  EXPECT_EQ(threads_per_job(4, 1, CpuBudget{2, 0}, &note), 1);   // single-threaded runs: count stands
  EXPECT_NE(note.find("4 runs at once on 2 usable CPU(s)"), std::string::npos) << note;
  EXPECT_EQ(threads_per_job(0, 3, CpuBudget{2, 0}, &note), 2);  // jobs 0 counts as 1
}
