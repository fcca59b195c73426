// Outlet flow rate (SPEC 6): the mass of grains crossing y = Hb downwards, counted from
// successive snapshots. A grain counts when it is seen above Hb and later below it, or
// when it has been recycled since it was last seen above (it must have left through the
// outlet). Snapshots must come more often than a grain falls from Hb to the bottom
// (validated: run.sample_interval_s). Shared by both engines.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "core/snapshot.hpp"

namespace hopper {

class OutletFlowCounter {
 public:
  explicit OutletFlowCounter(double baffle_height_m) : hb_(baffle_height_m) {}
  // Returns the net mass (kg) that crossed downwards since the previous snapshot.
  double update(const Snapshot& s);
  void save(std::ostream& out) const;  // for checkpoints
  void load(std::istream& in);

 private:
  double hb_;
  bool first_ = true;
  std::vector<std::uint8_t> above_;
  std::vector<std::uint32_t> generation_;
};

}  // namespace hopper
