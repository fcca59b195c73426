// A run as data: the sequence of phases the loop in run_loop.cpp drives (physics.md §5).
// Hopper scenes: pour, settle (unless a saved pile is given), open, transient, measure;
// free scenes: run. Observers may insert phases while it runs (a transient after an
// unclogging action), so the list is part of a checkpoint.
#pragma once
#include <cstdint>
#include <vector>

#include "core/scene.hpp"
#include "measure/observer.hpp"

namespace hopper {

struct Phase {
  PhaseKind kind = PhaseKind::run;
  std::int64_t samples = 0;  // sampled phases: how many sample intervals
};

inline bool is_sampled(PhaseKind k) {
  return k == PhaseKind::transient || k == PhaseKind::measure || k == PhaseKind::run;
}

std::vector<Phase> plan_phases(const Scene& s, bool from_pile, bool fill_only);

}  // namespace hopper
