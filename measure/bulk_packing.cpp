#include "bulk_packing.hpp"

#include <algorithm>
#include <cmath>

#include "core/binary_io.hpp"

namespace hopper {

BulkPacking::BulkPacking(const Scene& s)
    : width_(s.hopper.width_m),
      floor_(s.hopper.baffle_height_m),
      margin_(std::min(5 * s.max_diameter(), 0.25 * s.hopper.width_m)) {}

void BulkPacking::take(const Snapshot& snap) {
  if (taken_) return;
  region_ = bulk_region(snap, width_, floor_, margin_);
  packing_ = region_.y1 > region_.y0 ? packing_fraction(snap, region_) : NAN;
  taken_ = true;
}

void BulkPacking::end_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::settle) take(snap);
}

void BulkPacking::begin_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::open) take(snap);  // from a saved pile: the same grains as at the end of settling
}

void BulkPacking::save(std::ostream& o) const {
  bin::put(o, std::uint8_t(taken_)), bin::put(o, packing_), bin::put(o, region_);
}

void BulkPacking::load(std::istream& in) {
  std::uint8_t t = 0;
  bin::get(in, t), bin::get(in, packing_), bin::get(in, region_);
  taken_ = t != 0;
}

void BulkPacking::write(Measurement& m) const {
  m.values["packing_fraction"] = packing_;
  m.extra["region_mm"] = {region_.x0 * 1e3, region_.y0 * 1e3, region_.x1 * 1e3, region_.y1 * 1e3};
}

}  // namespace hopper
