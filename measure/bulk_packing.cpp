#include "bulk_packing.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/binary_io.hpp"
#include "stats.hpp"

namespace hopper {

BulkPacking::BulkPacking(const Scene& s)
    : width_(s.hopper.width_m),
      floor_(s.hopper.baffle_height_m),
      margin_(std::min(5 * s.max_diameter(), 0.25 * s.hopper.width_m)),
      d_max_(s.max_diameter()) {}

namespace {
// Standard error of the packing fractions of up to 4 x 4 sub-boxes of r, each at least 3 d_max on a side.
double sub_box_stderr(const Snapshot& snap, const Rect& r, double d_max) {
  const auto count = [&](double len) { return std::clamp(int(std::floor(len / (3 * d_max))), 1, 4); };
  const int nx = count(r.x1 - r.x0), ny = count(r.y1 - r.y0);
  if (nx * ny < 2) return NAN;
  std::vector<double> p;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x0 = r.x0 + (r.x1 - r.x0) * i / nx, x1 = r.x0 + (r.x1 - r.x0) * (i + 1) / nx;
      const double y0 = r.y0 + (r.y1 - r.y0) * j / ny, y1 = r.y0 + (r.y1 - r.y0) * (j + 1) / ny;
      p.push_back(packing_fraction(snap, {x0, y0, x1, y1}));
    }
  return mean_and_stderr(p).stderr_;
}
}  // namespace

void BulkPacking::take(const Snapshot& snap) {
  if (taken_) return;
  region_ = bulk_region(snap, width_, floor_, margin_);
  packing_ = region_.y1 > region_.y0 ? packing_fraction(snap, region_) : NAN;
  packing_err_ = region_.y1 > region_.y0 ? sub_box_stderr(snap, region_, d_max_) : NAN;
  taken_ = true;
}

void BulkPacking::end_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::settle) take(snap);
}

void BulkPacking::begin_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::open) take(snap);  // from a saved pile: the same grains as at the end of settling
}

void BulkPacking::save(std::ostream& o) const {
  bin::put(o, std::uint8_t(taken_)), bin::put(o, packing_), bin::put(o, packing_err_), bin::put(o, region_);
}

void BulkPacking::load(std::istream& in) {
  std::uint8_t t = 0;
  bin::get(in, t), bin::get(in, packing_), bin::get(in, packing_err_), bin::get(in, region_);
  taken_ = t != 0;
}

void BulkPacking::write(Measurement& m) const {
  m.values["packing_fraction"] = packing_;
  m.values["packing_fraction_err"] = packing_err_;
  m.extra["region_mm"] = {region_.x0 * 1e3, region_.y0 * 1e3, region_.x1 * 1e3, region_.y1 * 1e3};
}

}  // namespace hopper
