#include "key_area.hpp"

#include <cmath>
#include <numbers>

#include "annulus_area.hpp"
#include "core/binary_io.hpp"
#include "profile_stats.hpp"

namespace hopper {

KeyArea::KeyArea(const Scene& s)
    : cx_(0.5 * s.hopper.width_m),
      cy_(s.hopper.baffle_height_m),
      r_in_(0.5 * s.hopper.outlet_m),
      r_out_(0.5 * s.hopper.outlet_m + s.measure.key_area_width_ds * s.grains.small_diameter_m),
      sigma_(r_out_ - r_in_),
      area_(0.5 * std::numbers::pi * (r_out_ * r_out_ - r_in_ * r_in_)),
      m_small_(s.small_mass()),
      sectors_(int(s.measure.key_area_sectors)),
      blocks_(int(s.run.block_count)),
      part_(std::size_t(sectors_)) {}

KeyAreaSample KeyArea::measure(const Snapshot& snap) const {
  const std::size_t n_sec = std::size_t(sectors_);
  KeyAreaSample out;
  std::vector<double> a(n_sec, 0.0), av(n_sec, 0.0), q(n_sec, 0.0);
  double sum_a = 0, sum_av = 0, sum_q = 0;
  for (std::size_t i = 0; i < snap.size(); ++i) {
    if (!snap.active[i]) continue;
    const double r = snap.radius[i], dx = snap.x[i] - cx_, dy = snap.y[i] - cy_;
    // Cheap rejection first: the key area is a small region above the outlet.
    if (dy + r <= 0 || dx * dx + dy * dy >= (r_out_ + r) * (r_out_ + r)) continue;
    const double d = std::sqrt(dx * dx + dy * dy);
    if (d + r <= r_in_) continue;
    const double ai = disk_annulus_sector_areas(snap.x[i], snap.y[i], r, cx_, cy_, r_in_, r_out_, sectors_, part_.data());
    if (ai <= 0) continue;
    const double vn = d > 0 ? -(snap.vx[i] * dx + snap.vy[i] * dy) / d : 0.0;
    // Q's weight per unit area of the grain inside: (m_i / m_S) / A_g,i / sigma.
    const double w = snap.mass[i] / m_small_ / (std::numbers::pi * r * r) / sigma_;
    sum_a += ai, sum_av += ai * vn, sum_q += w * ai * vn;
    for (std::size_t k = 0; k < n_sec; ++k) {
      if (part_[k] <= 0) continue;
      a[k] += part_[k], av[k] += part_[k] * vn, q[k] += w * part_[k] * vn;
    }
  }
  out.packing = sum_a / area_;
  out.normal_velocity_m_s = sum_a > 0 ? sum_av / sum_a : NAN;
  out.flow_rate = sum_q;
  const double sector_area = area_ / double(n_sec);
  for (std::size_t k = 0; k < n_sec; ++k) {
    out.sector_packing.push_back(a[k] / sector_area);
    out.sector_velocity_m_s.push_back(a[k] > 0 ? av[k] / a[k] : NAN);
    out.sector_flow_rate.push_back(q[k]);
  }
  return out;
}

void KeyArea::observe(const Sample& s, Actions&) {
  if (!is_measured(s.phase)) return;
  const KeyAreaSample k = measure(s.snap);
  phi_.push_back(k.packing), vn_.push_back(k.normal_velocity_m_s), q_.push_back(k.flow_rate);
  sector_phi_.insert(sector_phi_.end(), k.sector_packing.begin(), k.sector_packing.end());
  sector_vn_.insert(sector_vn_.end(), k.sector_velocity_m_s.begin(), k.sector_velocity_m_s.end());
  sector_q_.insert(sector_q_.end(), k.sector_flow_rate.begin(), k.sector_flow_rate.end());
}

void KeyArea::save(std::ostream& o) const {
  for (const auto* v : {&phi_, &vn_, &q_, &sector_phi_, &sector_vn_, &sector_q_}) bin::put_vec(o, *v);
}

void KeyArea::load(std::istream& in) {
  for (auto* v : {&phi_, &vn_, &q_, &sector_phi_, &sector_vn_, &sector_q_}) bin::get_vec(in, *v);
  if (sector_phi_.size() != phi_.size() * std::size_t(sectors_))
    throw std::runtime_error("key_area: the checkpoint has another number of sectors");
}

void KeyArea::write(Measurement& m) const {
  m.estimates["packing_fraction"] = to_estimate(finite_block_average(phi_, blocks_), "-");
  m.estimates["normal_velocity"] = to_estimate(finite_block_average(vn_, blocks_), "m/s");
  m.estimates["flow_rate"] = to_estimate(finite_block_average(q_, blocks_), "m_S/s");
  m.series["packing_fraction"] = {"-", phi_};
  m.series["normal_velocity"] = {"m/s", vn_};
  m.series["flow_rate"] = {"m_S/s", q_};
  std::vector<double> theta;
  for (int k = 0; k < sectors_; ++k) theta.push_back((k + 0.5) * 180.0 / sectors_);
  const std::size_t n = std::size_t(sectors_);
  m.profiles["packing_fraction"] = table_profile(sector_phi_, n, blocks_, theta, "theta", "deg", "-");
  m.profiles["normal_velocity"] = table_profile(sector_vn_, n, blocks_, theta, "theta", "deg", "m/s");
  m.profiles["flow_rate"] = table_profile(sector_q_, n, blocks_, theta, "theta", "deg", "m_S/s");
  m.extra["centre_mm"] = {cx_ * 1e3, cy_ * 1e3};
  m.extra["r_in_mm"] = r_in_ * 1e3;
  m.extra["r_out_mm"] = r_out_ * 1e3;
  m.extra["sectors"] = sectors_;
}

}  // namespace hopper
