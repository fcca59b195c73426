// What the run protocol needs from an engine. The DEM engine and the Box2D baseline
// implement it; pouring, settling, measuring and writing are shared above it.
#pragma once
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
  // Hopper scenes: closed = the baffles span the whole width.
  virtual void set_outlet_open(bool open) = 0;
  // Advances by whole steps until time() has grown by `duration_s` (rounded to steps).
  // Hopper scenes recycle grains that leave through y < 0. Throws SimulationError.
  virtual void advance(double duration_s) = 0;
  virtual void snapshot(Snapshot& out) const = 0;
  virtual double time() const = 0;
  virtual std::uint64_t step() const = 0;
  virtual std::size_t grain_count() const = 0;
  virtual double kinetic_energy() const = 0;  // translational + rotational, J
  virtual double max_grain_top() const = 0;   // highest y + r of active grains, m (-inf if none)
  // Full state (grains, contact history, recycling queue, step counter).
  virtual void save_state(std::ostream& out) const = 0;
  virtual void load_state(std::istream& in) = 0;
};

}  // namespace hopper
