// "No allocation in the step loop" (issue 4), counted: every operator new of this test
// binary is counted, and a warm discharge (flow, recycling, list rebuilds, sorting) must
// allocate nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "engine/dem_engine.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace hopper;

TEST(NoAllocation, WarmDischargeStepsAllocateNothing) {
  Scene s = test::small_hopper();
  s.run.transient_s = 0.05, s.run.duration_s = 0.0;
  s.neighbor.sort_interval_builds = 2;  // sort often, so the test sees sorts too
  DemEngine e(s, 1);
  run_scene(s, e, RunOptions{});  // fill, open, transient: capacities grow here
  e.advance(0.05);                // warm the recycling queue and the lists
  const auto builds = e.stats().list_builds;
  const auto recycled = e.stats().recycled;
  const long before = g_allocations.load();
  e.advance(0.05);  // 50,000 steps of discharge
  const long allocations = g_allocations.load() - before;
  EXPECT_GT(e.stats().list_builds, builds + 5);  // rebuilds and sorts happened in the window
  EXPECT_GT(e.stats().recycled, recycled);       // and so did recycling
  EXPECT_EQ(allocations, 0);
}
