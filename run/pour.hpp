// physics.md §5, steps 2-3: pour grains into the closed hopper until the fill height is
// reached, then settle until the kinetic energy per grain is below the threshold.
// Ctrl-C (the engine's stop flag) stops either within one check interval: a fill is not
// checkpointed, it restarts from the beginning when run again (Interrupted says so).
#pragma once
#include "core/rng.hpp"
#include "core/scene.hpp"
#include "core/simulator.hpp"
#include "io/results_record.hpp"
#include "run/progress.hpp"

namespace hopper {

void pour(const Scene& s, Simulator& sim, Rng& rng, Progress& pr, FillInfo& f);
void settle(const Scene& s, Simulator& sim, Progress& pr, FillInfo& f);
// An unsettled pile (f.settled false): SimulationError naming the kinetic energy reached and
// the threshold, or a warning where settle.allow_unsettled says to go on.
void require_settled(const Scene& s, const FillInfo& f);

}  // namespace hopper
