#include "run/phases.hpp"

#include <cmath>

namespace hopper {

std::vector<Phase> plan_phases(const Scene& s, bool from_pile, bool fill_only) {
  const double dt = s.run.sample_interval_s;
  if (s.kind != SceneKind::hopper) return {{PhaseKind::run, std::llround(s.run.duration_s / dt)}};
  std::vector<Phase> p;
  if (!from_pile) p.push_back({PhaseKind::pour, 0}), p.push_back({PhaseKind::settle, 0});
  if (fill_only) return p;
  p.push_back({PhaseKind::open, 0});
  p.push_back({PhaseKind::transient, std::llround(s.run.transient_s / dt)});
  p.push_back({PhaseKind::measure, std::llround(s.run.duration_s / dt)});
  return p;
}

}  // namespace hopper
