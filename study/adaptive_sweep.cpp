#include "study/adaptive_sweep.hpp"

#include <fmt/format.h>

#include "core/input_error.hpp"
#include "core/scene_reader.hpp"
#include "study/sweep_table.hpp"

namespace hopper {

void check_replicas_quantity(const SweepFile& f) {
  if (!f.adaptive() || f.replicas_quantity != "key_area_flow") return;
  for (const SweepRow& p : f.points) {
    auto ov = f.base;
    ov.insert(ov.end(), p.overrides.begin(), p.overrides.end());
    if (!read_scene(f.scene_path, ov).measure.key_area)
      throw InputError(fmt::format("{}: replicas_quantity = \"key_area_flow\" needs measure.key_area = true; point {} "
                                   "has it off (its key-area flow rate is never measured)",
                                   f.path, p.name));
  }
}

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
