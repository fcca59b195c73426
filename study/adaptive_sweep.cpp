#include "study/adaptive_sweep.hpp"

#include <fmt/format.h>

#include "study/sweep_table.hpp"

namespace hopper {

std::vector<SweepRun> run_adaptive_sweep(const SweepFile& f, const SweepOptions& o, const SweepRunner& run,
                                         int* rounds) {
  std::vector<int> n(f.points.size(), f.replicas);
  for (int round = 1;; ++round) {
    std::vector<SweepRun> runs = run(replica_rows(f, n));
    const auto decisions = adaptive_decisions(f, o.out_dir, runs);
    int more = 0;
    for (std::size_t p = 0; p < f.points.size(); ++p)
      if (decisions.at(f.points[p].name).stop == std::string(kStopMore)) ++n[p], ++more;
    if (o.progress && more > 0)
      fmt::print(stderr, "adaptive replicas: round {}: {} of {} points need one more pile (target {:g} on {})\n",
                 round, more, f.points.size(), f.replicas_target, f.replicas_quantity);
    if (more == 0) {
      if (rounds) *rounds = round;
      return runs;
    }
  }
}

}  // namespace hopper
