#include "pile_structure.hpp"

#include <algorithm>

#include "core/binary_io.hpp"
#include "profile_stats.hpp"

namespace hopper {
namespace {
constexpr const char* kRegions[2] = {"bulk", "key_area"};
constexpr const char* kSeries[4] = {"psi6_global", "psi6_local", "crystalline_fraction", "z"};

double pick(const StructureSummary& s, int k) {
  const double v[4] = {s.psi6_global, s.psi6_local, s.crystalline_fraction, s.z};
  return v[k];
}
}  // namespace

Rect structure_bulk_region(const Scene& s, const Snapshot& snap) {
  return bulk_region(snap, s.hopper.width_m, s.hopper.baffle_height_m,
                     std::min(5 * s.max_diameter(), 0.25 * s.hopper.width_m));
}

PileStructure::PileStructure(const Scene& s)
    : width_(s.hopper.width_m),
      floor_(s.hopper.baffle_height_m),
      margin_(std::min(5 * s.max_diameter(), 0.25 * s.hopper.width_m)),  // as bulk_packing
      cx_(0.5 * s.hopper.width_m),
      r_in_(0.5 * s.hopper.outlet_m),
      r_out_(0.5 * s.hopper.outlet_m + s.measure.key_area_width_ds * s.grains.small_diameter_m),
      blocks_(int(s.run.block_count)) {}

void PileStructure::take_pile(const Snapshot& snap) {
  if (taken_) return;
  region_ = bulk_region(snap, width_, floor_, margin_);
  pile_ = summarize_structure(snap, grain_structure(snap), region_);
  taken_ = true;
}

void PileStructure::end_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::settle) take_pile(snap);
}

void PileStructure::begin_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::open) take_pile(snap);  // from a saved pile
}

void PileStructure::observe(const Sample& s, Actions&) {
  if (!is_measured(s.phase) || !taken_) return;
  const GrainStructure g = grain_structure(s.snap);
  const StructureSummary bulk = summarize_structure(s.snap, g, region_);
  const StructureSummary key = summarize_structure(s.snap, g, [&](double x, double y) {
    const double dx = x - cx_, dy = y - floor_, r2 = dx * dx + dy * dy;
    return dy > 0 && r2 >= r_in_ * r_in_ && r2 < r_out_ * r_out_;
  });
  for (int k = 0; k < 4; ++k) series_[0][k].push_back(pick(bulk, k)), series_[1][k].push_back(pick(key, k));
}

void PileStructure::save(std::ostream& o) const {
  bin::put(o, std::uint8_t(taken_)), bin::put(o, pile_), bin::put(o, region_);
  for (const auto& r : series_)
    for (const auto& v : r) bin::put_vec(o, v);
}

void PileStructure::load(std::istream& in) {
  std::uint8_t t = 0;
  bin::get(in, t), bin::get(in, pile_), bin::get(in, region_);
  for (auto& r : series_)
    for (auto& v : r) bin::get_vec(in, v);
  taken_ = t != 0;
}

void PileStructure::write(Measurement& m) const {
  m.values["pile_grains"] = double(pile_.grains);
  m.values["pile_psi6_global"] = pile_.psi6_global;
  m.values["pile_psi6_local"] = pile_.psi6_local;
  m.values["pile_crystalline_fraction"] = pile_.crystalline_fraction;
  m.values["pile_z"] = pile_.z;
  m.values["pile_z_no_rattlers"] = pile_.z_no_rattlers;
  m.values["pile_rattler_fraction"] = pile_.rattler_fraction;
  m.extra["region_mm"] = {region_.x0 * 1e3, region_.y0 * 1e3, region_.x1 * 1e3, region_.y1 * 1e3};
  m.extra["rules"] = {{"neighbour_factor", kNeighbourFactor},
                      {"crystalline_threshold", kCrystallineThreshold},
                      {"crystalline_min_neighbours", kCrystallineMinNeighbours},
                      {"contact_tolerance", kStructureContactTolerance},
                      {"rattler", "fewer than 2 contacts among non-rattlers, peeled iteratively"}};
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 4; ++k)
      if (!series_[r][k].empty())
        m.estimates[std::string(kRegions[r]) + "_" + kSeries[k]] = to_estimate(finite_block_average(series_[r][k], blocks_), "-");
}

}  // namespace hopper
