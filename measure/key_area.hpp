// The key area (paper Fig. 1b-c, Eq. 5 and Fig. 7; physics.md §6.2): the half annulus above the
// outlet, centre c = (W/2, Hb), inner radius D/2, width sigma. Per measured sample, from
// the exact area A_i of every grain inside it (measure/annulus_area.hpp):
//   packing fraction  phi = sum_i A_i / S_C,   S_C = pi (r_out^2 - r_in^2) / 2;
//   normal velocity   v_n,i = -v_i . (p_i - c) / |p_i - c|  (inward radial, at the centre);
//                     its mean is area-weighted: sum_i A_i v_n,i / sum_i A_i;
//   flow rate         Q = sum_i (m_i / m_S)(A_i / A_g,i) v_n,i / sigma  (m_S/s).
// Q is the annulus average of the mass flux through the arcs of radius r in
// [r_in, r_out], so in steady flow it equals the outlet flow rate (mass conservation).
// The same sums over each of N equal sectors give the angular profiles; a grain's part in
// sector k counts with the sector's area, so the sectors' q_k add up to Q exactly.
#pragma once
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"

namespace hopper {

// One sample's key-area sums (the observer's per-sample quantities, also for tests).
struct KeyAreaSample {
  double packing = 0, normal_velocity_m_s = NAN, flow_rate = 0;  // phi, mean v_n, Q (m_S/s)
  std::vector<double> sector_packing, sector_velocity_m_s, sector_flow_rate;
};

class KeyArea final : public Observer {
 public:
  explicit KeyArea(const Scene& s);
  std::string name() const override { return "key_area"; }
  void observe(const Sample& s, Actions& out) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;

  // The key-area quantities of one snapshot (pure; observe() records them).
  KeyAreaSample measure(const Snapshot& snap) const;
  double area_m2() const { return area_; }  // S_C
  double r_in_m() const { return r_in_; }
  double r_out_m() const { return r_out_; }

 private:
  double cx_, cy_, r_in_, r_out_, sigma_, area_, m_small_;
  int sectors_, blocks_;
  mutable std::vector<double> part_;  // scratch: one grain's sector areas
  // Per measured sample; the sector series are sample-major (sample * N + k).
  std::vector<double> phi_, vn_, q_;
  std::vector<double> sector_phi_, sector_vn_, sector_q_;
};

}  // namespace hopper
