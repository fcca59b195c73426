// Bulk packing fraction of the settled pile (physics.md §6.3): exact disk areas inside a
// rectangle `margin` away from the side walls, the floor at Hb and the free surface
// (margin = min(5 d_max, W/4)). Taken once, from the settled pile: at the end of the
// settle phase, or at the opening when the run starts from a saved pile.
// Its error bar is a spatial spread, not a time error: the region is cut into up to 4 x 4
// equal sub-boxes (fewer where a side holds less than 4 x 3 d_max; at least 2 in all), and
// packing_fraction_err is the standard error of their packing fractions (sd / sqrt(n)).
#pragma once
#include "core/scene.hpp"
#include "observer.hpp"
#include "packing.hpp"

namespace hopper {

class BulkPacking final : public Observer {
 public:
  explicit BulkPacking(const Scene& s);
  std::string name() const override { return "bulk_packing"; }
  void end_phase(PhaseKind k, const Snapshot& snap) override;
  void begin_phase(PhaseKind k, const Snapshot& snap) override;
  void observe(const Sample&, Actions&) override {}
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;

 private:
  void take(const Snapshot& snap);
  double width_, floor_, margin_, d_max_;
  bool taken_ = false;
  double packing_ = NAN, packing_err_ = NAN;
  Rect region_{0, 0, 0, 0};
};

}  // namespace hopper
