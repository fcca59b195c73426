#include "study/sweep_order.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace hopper {

std::vector<std::size_t> schedule_order(const std::vector<ScheduledJob>& jobs) {
  const std::size_t n = jobs.size();
  // A cost that is not a number (an estimate that failed) sorts as 0: last, not anywhere.
  const auto cost = [&](std::size_t k) { return std::isfinite(jobs[k].cost) ? jobs[k].cost : 0.0; };
  std::vector<bool> needed(n, false);
  std::vector<double> longest_waiting(n, 0.0);
  for (std::size_t k = 0; k < n; ++k)
    if (jobs[k].needs != kNoJob && jobs[k].needs < n) {
      needed[jobs[k].needs] = true;
      longest_waiting[jobs[k].needs] = std::max(longest_waiting[jobs[k].needs], cost(k));
    }
  // Sort key: (not needed by any, -(priority), index). Jobs others wait for first.
  const auto key = [&](std::size_t k) {
    const double priority = needed[k] ? cost(k) + longest_waiting[k] : cost(k);
    return std::make_tuple(!needed[k], -priority, k);
  };
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  return order;
}

std::size_t next_ready(const std::vector<std::size_t>& order, const std::vector<ScheduledJob>& jobs,
                       const std::vector<bool>& started, const std::vector<bool>& finished) {
  for (const std::size_t k : order) {
    if (started[k]) continue;
    const std::size_t d = jobs[k].needs;
    if (d == kNoJob || d >= jobs.size() || finished[d]) return k;
  }
  return kNoJob;
}

}  // namespace hopper
