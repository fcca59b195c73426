// The one interface every measurement implements. The run loop (run/run_loop.cpp)
// drives a list of observers for any engine: it hands each the snapshot of every sample
// with the phase it belongs to; an observer keeps its own part of a checkpoint, writes
// its own part of the results, and may ask the loop for actions (stop the phase, remove
// or kick grains, insert a transient). A new measurement is one file here and one line
// in measure/observers.cpp where the scene says it is wanted; an observer the scene does
// not ask for is never made, so it costs nothing.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/simulator.hpp"
#include "core/snapshot.hpp"
#include "io/results_record.hpp"

namespace hopper {

// The phases of a run (physics.md §5), in the order a hopper run uses them; `run` is a free
// scene's only phase. Stored in checkpoints by value: append new kinds at the end.
enum class PhaseKind : std::uint8_t { pour, settle, open, transient, measure, run, unclog };
const char* phase_name(PhaseKind k);
// The phases whose samples are measured (time-averaged quantities, series).
inline bool is_measured(PhaseKind k) { return k == PhaseKind::measure || k == PhaseKind::run; }

struct Sample {
  const Snapshot& snap;   // the grains at the end of the sample, id order
  PhaseKind phase;
  double dt_s;            // simulated time since the previous sample
  const Simulator& sim;   // for what only the engine knows (its own energy sum)
  std::int64_t index;     // this sample's number in its phase, 0-based
  std::int64_t samples;   // the phase's planned length
};

// What observers ask of the loop after a sample. The loop applies removals and kicks
// before the next sample and tells every observer (on_edit); `stop_phase` ends the
// current phase; `insert_transient_s` > 0 puts a transient of that length next.
struct Actions {
  bool stop_phase = false;
  std::vector<std::uint32_t> remove;  // grain ids
  RemoveMode remove_mode = RemoveMode::reenter;
  std::vector<GrainKick> kick;
  double insert_transient_s = 0;
  std::string why;  // for the progress line and the log
};

class Observer {
 public:
  virtual ~Observer() = default;
  // Its key in results.json's "measurements" and in checkpoints.
  virtual std::string name() const = 0;
  // The snapshot at the start / end of a phase (the settled pile: end of settle, start of open).
  virtual void begin_phase(PhaseKind, const Snapshot&) {}
  virtual void end_phase(PhaseKind, const Snapshot&) {}
  virtual void observe(const Sample& s, Actions& out) = 0;
  // The loop removed or kicked these grains; `after` shows them after the edit.
  virtual void on_edit(const Snapshot& /*after*/, std::span<const std::uint32_t> /*ids*/) {}
  virtual void save(std::ostream& out) const = 0;
  virtual void load(std::istream& in) = 0;
  // Its part of the results: called once at the end of the run.
  virtual void write(Measurement& out) const = 0;
  // The run's whole list, handed over once it is complete (for observers that read others).
  virtual void bind(const std::vector<std::unique_ptr<Observer>>& /*all*/) {}
  // A per-sample series it keeps, by key (for observers that decide on others' data,
  // e.g. the adaptive stop); nullptr when it has none of that name.
  virtual const std::vector<double>* series_data(const std::string& /*key*/) const { return nullptr; }
};

}  // namespace hopper
