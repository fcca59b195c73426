// Time-averaged fields on a grid over the hopper (paper Fig. 2 and 5; physics.md §6.4): square cells
// of side c over [0, W] x [0, H] (nx = ceil(W / c), ny = ceil(H / c); the last column and row
// are clipped to the hopper, and their packing uses the clipped area). Per measured sample,
// with the exact area a_ic of grain i in cell c (measure/disk_area.hpp; only the few cells a
// grain's bounding box touches):
//   packing fraction  = time mean of sum_i a_ic / (cell area);
//   velocity          = sum_{t,i} a_ic v_i / sum_{t,i} a_ic (area-weighted over grains and time);
//   force             = sum_{t,i} a_ic F_i / sum_{t,i} a_ic (area-weighted over grains and time),
//                       F_i by measure.force_scalar, in units of m_S g* (force_unit):
//     mean_grain_contact (default, the paper's "contact force between grains"): the mean
//                       magnitude of grain i's grain-grain contact forces, f_grain_sum_i /
//                       n_grain_contacts_i; walls left out; 0 for a grain with no grain-grain
//                       contact (it keeps its area weight, as in the packing and velocity maps);
//     sum_all_contacts: f_sum_i, the sum of all its contact-force magnitudes, walls included.
//                       A replayed dump has no per-contact forces: NaN in the default.
// Cells no grain ever covered have NaN velocity and force. Errors of packing and v_y per cell:
// the standard error over run.block_count blocks of consecutive samples (block b holds the
// samples k with k B / N_planned = b, N_planned = run.duration_s / run.sample_interval_s;
// blocks left empty by a shortened run are left out). The arrays go to RUN_DIR/fields.bin
// (raw little-endian float64, one array after another, index iy * nx + ix, iy = 0 at y = 0);
// results.json holds only their description.
// With measure.structure = true one more array, psi6_local (physics.md §6.10): per cell, the
// mean |psi_6,i| (measure/structure.hpp) of the active grains whose centres lie in the cell,
// over all measured samples and grains, sum_{t,i in c} |psi_6,i| / #{(t,i) in c} (NaN where no
// centre ever was); without it the arrays, fields.bin and the checkpoint part are as before.
#pragma once
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"

namespace hopper {

struct FieldArrays {
  int nx = 0, ny = 0;
  double cell_m = 0;
  std::size_t samples = 0;
  std::vector<double> packing, vx_m_s, vy_m_s, force_mS_gstar, packing_stderr, vy_stderr_m_s;
  std::vector<double> psi6_local;  // empty unless measure.structure
};

// F_i of one grain of a snapshot, in N (divide by m_S g* for the map's unit).
double grain_force_scalar(const Snapshot& g, std::size_t i, ForceScalar scalar);
// "mean_grain_contact" | "sum_all_contacts" (results' fields.extra.force_scalar); a fields
// measurement without that key was written before issue 18: "sum_all_contacts".
const char* force_scalar_name(ForceScalar scalar);

class Fields final : public Observer {
 public:
  // out_dir "": no sidecar file (tests read arrays()).
  Fields(const Scene& s, std::string out_dir);
  std::string name() const override { return "fields"; }
  void observe(const Sample& s, Actions& out) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;

  FieldArrays arrays() const;  // the time averages so far
  static constexpr const char* kFile = "fields.bin";

 private:
  std::size_t cells() const { return std::size_t(nx_) * std::size_t(ny_); }
  double cell_area(int ix, int iy) const;
  std::string out_dir_;
  double width_, height_, cell_, force_unit_;
  ForceScalar force_scalar_;
  bool structure_;  // measure.structure: the psi6_local array
  int nx_, ny_, blocks_;
  std::int64_t planned_;  // measured samples the scene plans (for the block of a sample)
  std::uint64_t samples_ = 0;
  std::vector<std::uint64_t> block_samples_;  // per block
  // Per block (block-major: b * cells + c): sum a, sum a v_y. Totals over all samples:
  // sum a v_x, sum a F.
  std::vector<double> a_, avy_;
  std::vector<double> avx_, af_;
  // With structure_: per cell, sum over samples and centres in it of |psi_6,i|, and their count.
  std::vector<double> psi6_sum_, psi6_n_;
};

}  // namespace hopper
