// What the run protocol needs from an engine. The DEM engine and the Box2D baseline
// implement it; pouring, settling, measuring and writing are shared above it.
#pragma once
#include <csignal>
#include <cstdint>
#include <iosfwd>
#include <span>
#include <stdexcept>
#include <string>

#include "snapshot.hpp"

namespace hopper {

struct GrainSpec {  // a grain to insert, SI
  double x, y, vx, vy, omega, radius;
  std::uint8_t species;
};

// A velocity set on a grain by an unclogging action (SI).
struct GrainKick {
  std::uint32_t id;
  double vx, vy, omega;
};

// What happens to a removed grain: it re-enters at the top through the recycling queue
// (count and mass kept, its generation grows when it re-enters), or it leaves for good.
enum class RemoveMode : std::uint8_t { reenter, leave };

// A run that cannot go on (NaN, deep overlap, a grain leaving the domain, runaway speed).
// The message names the step, the grains and the likely cause.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Simulator {
 public:
  virtual ~Simulator() = default;
  virtual std::string engine_name() const = 0;
  // Inserts grains (ids continue from grain_count()); they must not overlap existing ones.
  virtual void add_grains(std::span<const GrainSpec> grains) = 0;
  // Grain edits (unclogging): ids that are unknown or already inactive are ignored.
  // A re-entering grain waits, at rest, in the recycling queue and enters at the top
  // like a recycled one (never overlapping); a grain that leaves stays inactive.
  virtual void remove_grains(std::span<const std::uint32_t> ids, RemoveMode mode) = 0;
  virtual void kick_grains(std::span<const GrainKick> kicks) = 0;
  // Hopper scenes: closed = the baffles span the whole width.
  virtual void set_outlet_open(bool open) = 0;
  // The contact material from now on: grain-grain and grain-wall sliding friction, normal
  // restitution (physics.md §5: the fill's properties, then the scene's before the outlet
  // opens; run/fill_material.hpp). Every other material constant stays the scene's.
  virtual void set_contact_material(double friction, double wall_friction, double restitution) = 0;
  // Advances by whole steps until time() has grown by `duration_s` (rounded to steps).
  // Hopper scenes recycle grains that leave through y < 0. Throws SimulationError.
  // Returns early, between two steps, once the stop flag is set (stop_requested()).
  virtual void advance(double duration_s) = 0;
  virtual double time_step() const = 0;  // s, one step of advance()
  virtual void snapshot(Snapshot& out) const = 0;
  virtual double time() const = 0;
  virtual std::uint64_t step() const = 0;
  virtual std::size_t grain_count() const = 0;
  // Translational + rotational, J: kinetic_energy(Snapshot) of this instant (snapshot.hpp).
  double kinetic_energy() const {
    Snapshot s;
    snapshot(s);
    return hopper::kinetic_energy(s);
  }
  virtual double max_grain_top() const = 0;   // highest y + r of active grains, m (-inf if none)
  // Threads the engine's passes use now: the DEM engine steps a scene below
  // DemEngine::kParallelMinGrains on one, whatever was asked; Box2D is serial.
  virtual int threads_used() const { return 1; }
  // Full state (grains, contact history, recycling queue, step counter).
  virtual void save_state(std::ostream& out) const = 0;
  virtual void load_state(std::istream& in) = 0;

  // A flag set by a signal handler (Ctrl-C): advance() checks it every kStopCheckSteps.
  void set_stop_flag(const volatile std::sig_atomic_t* flag) { stop_ = flag; }
  bool stop_requested() const { return stop_ && *stop_; }
  static constexpr std::int64_t kStopCheckSteps = 512;

 private:
  const volatile std::sig_atomic_t* stop_ = nullptr;
};

}  // namespace hopper
