// The sweep's start order (study/sweep_order.hpp, issue 21.6): piles first, longest chain
// first, then runs longest first by estimated cost, ties by index; a run waiting for a
// pile never starts before that pile is done. Checked on costs given by hand, on a
// simulated 2-core schedule (simulated time, nothing timed), and on plan_sweep's order for
// rows of the small hopper whose estimated cost differs (run/derived.hpp estimated_cost).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/scene_reader.hpp"
#include "run/derived.hpp"
#include "study/sweep.hpp"
#include "study/sweep_order.hpp"

using namespace hopper;

namespace {

using Order = std::vector<std::size_t>;

// Simulates `workers` slots, each job lasting its cost: the start order and the finish
// time of the last job. Every start is checked against its dependency's finish.
struct Simulated {
  Order starts;
  double makespan = 0;
};
Simulated simulate(const std::vector<ScheduledJob>& jobs, std::size_t workers) {
  const Order order = schedule_order(jobs);
  std::vector<bool> started(jobs.size(), false), finished(jobs.size(), false);
  std::vector<double> end(jobs.size(), 0);
  std::vector<std::size_t> running;
  Simulated s;
  double now = 0;
  while (s.starts.size() < jobs.size() || !running.empty()) {
    while (running.size() < workers) {
      const std::size_t k = next_ready(order, jobs, started, finished);
      if (k == kNoJob) break;
      if (jobs[k].needs != kNoJob) {
        EXPECT_GE(now, end[jobs[k].needs]) << "job " << k << " started before its pile";
      }
      started[k] = true, end[k] = now + jobs[k].cost, running.push_back(k), s.starts.push_back(k);
    }
    if (running.empty()) break;  // nothing can start: a test failure below
    std::size_t first = 0;       // the next to finish; ties by index
    for (std::size_t i = 1; i < running.size(); ++i)
      if (end[running[i]] < end[running[first]] ||
          (end[running[i]] == end[running[first]] && running[i] < running[first]))
        first = i;
    now = end[running[first]], finished[running[first]] = true, s.makespan = std::max(s.makespan, now);
    running.erase(running.begin() + std::ptrdiff_t(first));
  }
  EXPECT_EQ(s.starts.size(), jobs.size());
  return s;
}

}  // namespace

TEST(SweepOrder, RunsLongestFirstTiesByIndex) {
  const std::vector<ScheduledJob> jobs = {{1}, {5}, {3}, {5}, {2}, {3}};
  EXPECT_EQ(schedule_order(jobs), (Order{1, 3, 2, 5, 4, 0}));
  EXPECT_TRUE(schedule_order({}).empty());
}

TEST(SweepOrder, AnEstimateThatFailedSortsLast) {
  const std::vector<ScheduledJob> jobs = {{NAN}, {2}, {INFINITY}, {0}, {1}};
  EXPECT_EQ(schedule_order(jobs), (Order{1, 4, 0, 2, 3}));
}

// Piles 0 (cheap, but the costliest run waits for it) and 1 (dearer, cheap runs) come first,
// by their chain: 0's is 1 + 9, 1's is 4 + 2. Then the runs by cost, the independent one
// among them.
TEST(SweepOrder, PilesFirstByLongestChainThenRunsByCost) {
  const std::vector<ScheduledJob> jobs = {{1},    {4},    {9, 0}, {2, 1}, {2, 1},
                                          {3, 0}, {7},    {2, 0}};
  EXPECT_EQ(schedule_order(jobs), (Order{0, 1, 2, 6, 5, 3, 4, 7}));
}

// On 2 workers, a run waiting for a pile starts only when the pile is done; meanwhile the
// free worker takes the next pile, then an independent run.
TEST(SweepOrder, WaitsForItsPileAndKeepsTheOtherWorkerBusy) {
  const std::vector<ScheduledJob> jobs = {{2}, {1}, {6, 0}, {3, 1}, {4}, {1, 0}};
  const Simulated s = simulate(jobs, 2);
  // t=0: piles 0 and 1; t=1: pile 1 done, run 2 still waits for pile 0, so run 4 (before
  // run 3 by cost) starts; t=2: pile 0 done, run 2 starts; t=5: run 3; t=8: run 5.
  EXPECT_EQ(s.starts, (Order{0, 1, 4, 2, 3, 5}));
  EXPECT_EQ(s.makespan, 9);
}

// Why longest first: one long run among short ones. In row order the long one starts last
// and runs alone; longest first it runs beside the short ones.
TEST(SweepOrder, LongestFirstShortensTheSweep) {
  const std::vector<ScheduledJob> jobs = {{1}, {1}, {1}, {1}, {4}};
  EXPECT_EQ(simulate(jobs, 2).makespan, 4);
  double w[2] = {0, 0};  // each job in row order onto the first free worker
  for (const auto& j : jobs) *std::min_element(w, w + 2) += j.cost;
  EXPECT_EQ(std::max(w[0], w[1]), 6);
}

TEST(SweepOrder, NextReadyWaitsForTheDependency) {
  const std::vector<ScheduledJob> jobs = {{1}, {9, 0}};
  const Order order = schedule_order(jobs);
  std::vector<bool> started = {true, false}, finished = {false, false};
  EXPECT_EQ(next_ready(order, jobs, started, finished), kNoJob);
  finished[0] = true;
  EXPECT_EQ(next_ready(order, jobs, started, finished), 1u);
}

// The plan: rows measured 0.06, 0.3 and 0.1 s share one pile; their runs come longest
// first, and their costs are the estimate `hopper check` uses, less the pour.
TEST(SweepOrder, PlanOrdersRunsByTheCheckEstimate) {
  SweepOptions o;
  o.scene_path = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";
  o.out_dir = "/nonexistent/plan-only";  // plan_sweep creates nothing
  std::vector<SweepRow> rows(4);
  const char* names[] = {"r0", "r1", "r2", "r3"};
  const char* durations[] = {"run.duration_s=0.06", "run.duration_s=0.3", "run.duration_s=0.1", "run.duration_s=0.1"};
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k].name = names[k], rows[k].overrides = {durations[k]};
  const SweepPlan plan = plan_sweep(o, rows);
  ASSERT_EQ(plan.piles.size(), 1u);
  ASSERT_EQ(plan.commands.size(), 4u);
  EXPECT_EQ(plan.commands[0].row, 1u);
  EXPECT_EQ(plan.commands[1].row, 2u);  // ties (rows 2 and 3) in row order
  EXPECT_EQ(plan.commands[2].row, 3u);
  EXPECT_EQ(plan.commands[3].row, 0u);
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(plan.runs[k].row.name, rows[k].name);  // rows untouched
  const CostEstimate c = estimated_cost(read_scene(o.scene_path, {"run.duration_s=0.3"}));
  EXPECT_GT(c.fill_particle_steps(), 0);
  EXPECT_DOUBLE_EQ(plan.commands[0].cost, c.after_fill_particle_steps());
  EXPECT_DOUBLE_EQ(plan.piles[0].cost, c.fill_particle_steps());
  EXPECT_NEAR(c.fill_particle_steps() + c.after_fill_particle_steps(), c.particle_steps(), 1e-9 * c.particle_steps());
}

// A Box2D row counts Box2D's steps (box2d.dt_s / substeps), not the DEM's.
TEST(SweepOrder, Box2dRowsCountTheirOwnSteps) {
  const Scene s = read_scene(std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml");
  const CostEstimate dem = estimated_cost(s), box2d = estimated_cost(s, "box2d");
  EXPECT_DOUBLE_EQ(box2d.dt_s, s.box2d.dt_s / double(std::max<std::int64_t>(1, s.box2d.substeps)));
  EXPECT_DOUBLE_EQ(box2d.particle_steps() * box2d.dt_s, dem.particle_steps() * dem.dt_s);
}
