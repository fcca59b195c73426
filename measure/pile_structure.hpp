// The structure observer (physics.md §6.10; rules in measure/structure.hpp): psi_6 and the
// coordination number of the settled pile in its bulk region (the region of
// measure/bulk_packing.hpp), and, in every measured sample, the same in that region and in
// the key area (grain centres in the half annulus of measure/key_area.hpp), block-averaged.
// Only made when the scene asks (measure.structure): each sample costs a neighbour search
// over all grains (about as much as one neighbour-list build of the engine).
#pragma once
#include "core/scene.hpp"
#include "observer.hpp"
#include "structure.hpp"

namespace hopper {

// The settled pile's bulk region the observer measures (bulk_region of measure/packing.hpp,
// with bulk_packing's margin min(5 d_max, W / 4)); `hopper export structure` uses it too.
Rect structure_bulk_region(const Scene& s, const Snapshot& snap);

class PileStructure final : public Observer {
 public:
  explicit PileStructure(const Scene& s);
  std::string name() const override { return "structure"; }
  void end_phase(PhaseKind k, const Snapshot& snap) override;
  void begin_phase(PhaseKind k, const Snapshot& snap) override;
  void observe(const Sample& s, Actions& out) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;

 private:
  void take_pile(const Snapshot& snap);
  double width_, floor_, margin_, cx_, r_in_, r_out_;
  int blocks_;
  bool taken_ = false;
  StructureSummary pile_;
  Rect region_{0, 0, 0, 0};
  // Per measured sample: bulk region, then key area; psi6_global, psi6_local, crystalline, z.
  std::vector<double> series_[2][4];
};

}  // namespace hopper
