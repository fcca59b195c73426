// Quantities derived from a scene, listed once for `hopper check` and the results file.
#pragma once
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.hpp"

namespace hopper {

struct Derived {
  std::string name;
  double value;
  std::string unit;
  std::string doc;
};

std::vector<Derived> derived_quantities(const Scene& s);

// Particle-steps per second on one thread: the default scene measured on the development
// machine (README), for the cost estimates.
inline constexpr double kParticleStepsPerS = 3e7;

// When an adaptive run (run.target_rel_error > 0) is expected to stop, an estimate for
// `hopper check` (physics.md §5, "Expected stop"). Assumed: a flow rate's block-averaged
// relative error is F / sqrt(N), N the grains out in the measured time (a counting error:
// it falls as 1/sqrt(T)), F = 0.5, the validation campaign's median (its runs: 0.24-0.86);
// the rate of grains from the 2D Beverloo law, area per second C sqrt(g*) (D - k d_m)^{3/2}
// over the mean grain area, with C = 1.0 and k = 2.1 (the campaign's fits: C 0.93-1.05 in
// grain area, k 1.9-2.3). The stop lies in [run.min_duration_s, run.duration_s]: no flow
// (D <= k d_m) gives the cap. Only the flow rates have this model: NaN for phi and v_n.
inline constexpr double kExpectedFano = 0.5, kExpectedBeverlooC = 1.0, kExpectedBeverlooK = 2.1;
struct ExpectedStop {
  double grains_per_s = NAN;  // expected outflow
  double measured_s = NAN;    // expected measured time at the stop
};
ExpectedStop expected_stop(const Scene& s);

// The work of one run in particle-steps (grains x steps), the one estimate behind
// `hopper check`'s costs and the sweep's schedule (study/sweep_order.hpp). A hopper run is
// its fill (pour + settle, estimated) and what follows it (transient + measured), split so
// that a run started from a shared pile costs only the second part. Measured: to the
// expected adaptive stop where expected_stop has one, else to the cap run.duration_s.
// Clogging's avalanche-count stop has no model here: its runs count at the cap. For the
// Box2D engine the steps are its own (box2d.dt_s, times its substeps): a step of either
// engine is counted alike, an estimate only good for ordering runs of one engine.
struct CostEstimate {
  double grains = 0;
  double fill_s = 0;          // simulated seconds of pour + settle (0 for a free scene)
  double sim_s_cap = 0;       // whole protocol, measured to run.duration_s
  double sim_s_expected = 0;  // whole protocol, measured to the expected stop (= sim_s_cap without one)
  double dt_s = 1;
  double fill_particle_steps() const { return grains * fill_s / dt_s; }
  double after_fill_particle_steps() const { return grains * (sim_s_expected - fill_s) / dt_s; }
  double particle_steps() const { return grains * sim_s_expected / dt_s; }
};
CostEstimate estimated_cost(const Scene& s, std::string_view engine = "dem");

}  // namespace hopper
