// The two state files of the protocol, written atomically, with one shared header
// (magic, the hash they were written for, the engine) checked by one function:
// - the pile (physics.md §5, step 3): the settled pile, reused for any outlet of the same fill;
// - the checkpoint: everything a run needs to continue bit-identically (the cursor, the
//   phases, the RNG, every observer's own part, the engine state).
// Any read error is an InputError naming the file.
#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/rng.hpp"
#include "core/scene.hpp"
#include "core/simulator.hpp"
#include "io/results_record.hpp"
#include "measure/observer.hpp"
#include "run/phases.hpp"

namespace hopper {

// Where a run stands: phase `phase` of the list, `k` samples done in it; a sample cut
// short by Ctrl-C continues to `sample_end_step` from `sample_start_s`.
struct Cursor {
  std::uint64_t phase = 0;
  std::int64_t k = 0;
  std::uint64_t sample_end_step = 0;  // 0: no sample in progress
  double sample_start_s = 0;
  double measured_wall_s = 0, measured_sim_s = 0;
  std::uint64_t measured_steps = 0;
  double next_checkpoint_s = 0;
};

// A hash of what determines the settled pile: the parameters that shape it
// (ParamSpec::shapes_pile: everything but the outlet, [run], [clog], [measure], [output]).
std::string fill_hash(const Scene& s, std::string_view engine);

void save_pile(const std::string& path, const Scene& s, const Simulator& sim, const FillInfo& f, const Rng& rng);
// `any_fill`: accept a pile of another time step or material (trade studies).
FillInfo load_pile(const std::string& path, const Scene& s, Simulator& sim, Rng& rng, bool any_fill);

struct RunState {
  Cursor cursor;
  std::vector<Phase> phases;
  FillInfo fill;
  std::vector<double> t_s;
  std::vector<std::unique_ptr<Observer>>* observers = nullptr;
};

void save_checkpoint(const std::string& path, const Scene& s, const Simulator& sim, const RunState& st,
                     const Rng& rng);
void load_checkpoint(const std::string& path, const Scene& s, Simulator& sim, RunState& st, Rng& rng);

}  // namespace hopper
