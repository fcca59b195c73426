// The order a sweep starts its jobs in (issue 21.6): the piles (`hopper fill`) first,
// longest chain first, then the runs longest first by estimated cost. Longest first keeps
// every core busy to the end: a long run started last would leave the other cores idle
// while it finishes. A run that starts from a shared pile waits for that pile's job.
// Pure functions, so that the order is tested without running anything; the order only
// decides when each run starts, never what it computes (each run's output depends on its
// row alone).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hopper {

inline constexpr std::size_t kNoJob = SIZE_MAX;

struct ScheduledJob {
  double cost = 0;            // estimated particle-steps (run/derived.hpp estimated_cost)
  std::size_t needs = kNoJob;  // the job (a pile) that must finish before this one starts
};

// Every job's index once, in the order to start them: the jobs others wait for first,
// by their chain (own cost + the costliest job waiting for it) descending, then the rest
// by cost descending; ties by index, so the same jobs give the same order. A dependency
// comes before the jobs that need it (one level, as in a sweep: a pile needs nothing).
std::vector<std::size_t> schedule_order(const std::vector<ScheduledJob>& jobs);

// The first job of `order` not yet started whose dependency has finished; kNoJob when none
// can start now. started and finished are indexed by job.
std::size_t next_ready(const std::vector<std::size_t>& order, const std::vector<ScheduledJob>& jobs,
                       const std::vector<bool>& started, const std::vector<bool>& finished);

// How the sweep's log names this order (one line, written once).
inline constexpr const char* kScheduleOrderText =
    "order: piles first, then runs longest first by estimated cost (grains x steps to the expected stop, as "
    "`hopper check`)";

}  // namespace hopper
