// Outlet flow rate (physics.md §6.1): the mass of grains crossing y = Hb downwards, counted from
// successive snapshots. A grain counts when it is seen above Hb and later below it, or
// when it has been recycled since it was last seen above (it must have left through the
// outlet). Snapshots must come more often than a grain falls from Hb to the bottom
// (validated: run.sample_interval_s). Shared by both engines.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "core/scene.hpp"
#include "core/snapshot.hpp"
#include "observer.hpp"

namespace hopper {

class OutletFlowCounter {
 public:
  explicit OutletFlowCounter(double baffle_height_m) : hb_(baffle_height_m) {}
  // Returns the net mass (kg) that crossed downwards since the previous snapshot.
  double update(const Snapshot& s);
  // The net number of grains in that mass (for avalanche sizes in grains).
  std::int64_t last_grains() const { return last_grains_; }
  // Grains taken out by an edit (not through the outlet): seen afresh, never counted.
  void resync(const Snapshot& s, std::span<const std::uint32_t> ids);
  void save(std::ostream& out) const;  // for checkpoints
  void load(std::istream& in);

 private:
  double hb_;
  bool first_ = true;
  std::int64_t last_grains_ = 0;  // of the last update only: not part of a checkpoint
  std::vector<std::uint8_t> above_;
  std::vector<std::uint32_t> generation_;
};

// The observer: counts from the opening on; in measured phases one flow-rate sample per
// sample interval (m_S/s), block-averaged at the end. A measured window in which no
// grain left at all is reported as clogged, not as a steady flow of zero.
class OutletFlow final : public Observer {
 public:
  explicit OutletFlow(const Scene& s);
  std::string name() const override { return "outlet_flow"; }
  void begin_phase(PhaseKind k, const Snapshot& snap) override;
  void observe(const Sample& s, Actions& out) override;
  void on_edit(const Snapshot& after, std::span<const std::uint32_t> ids) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;
  // "flow_rate": the measured series; "transient_flow_rate": the same during transients.
  const std::vector<double>* series_data(const std::string& key) const override;

 private:
  OutletFlowCounter counter_;
  double m_small_;
  int blocks_;
  std::vector<double> rate_;  // m_S/s per measured sample
  std::vector<double> transient_rate_;  // m_S/s per transient sample
  double mass_out_kg_ = 0;    // in measured phases
};

}  // namespace hopper
