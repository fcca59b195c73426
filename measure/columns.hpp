// Vertical-velocity columns (paper Fig. 8; physics.md §6.5): columns A(A'), B(B'), C(C'), D(D') and E,
// each `column_width` wide, from the baffles (y = Hb) up `column_height`, cut into cells of
// `column_cell`; centres at the given distances from the axis x = W/2, A..D mirrored left
// and right, E single (a distance 0 puts it on the axis). Per measured sample and cell: the
// area-weighted mean v_y = sum_i a_ic v_y,i / sum_i a_ic with exact disk-rectangle areas; a
// mirror pair is pooled (both cells' sums together, so equal areas give the mean of the two
// sides). The profile is the time average over the samples where the cell held grain area,
// with block-averaged standard errors. Columns not wholly inside [0, W], and cells above the
// hopper's top, are skipped and listed.
//
// Critical transition height H_c (paper Sec. III; physics.md §6.5): with g_j = |v_E - v_B| - t |v_E|
// (t = critical_height_threshold) at the cell centres h_j, scanning from the top cell down
// over cells where both profiles are finite, the first cell j with g_j > 0 marks the
// transition; H_c is where g crosses 0, interpolated linearly between that cell's centre and
// the one above. Above H_c every cell satisfies |v_E - v_B| <= t |v_E|. If the top cell
// already exceeds, H_c is the top cell's centre (a lower bound, flagged); if no cell
// exceeds, H_c = 0. Error: H_c of each block's mean profiles, standard error over blocks;
// none for a lower bound. Written: values critical_height_mm, critical_height_err_mm; extra
// critical_height_kind (crossing | lower_bound | uniform | none), critical_height_note (why,
// for all but a crossing with its error bar), critical_height_at_top.
//
// Funnel depth H_f (physics.md §6.5; issue 20): the integral of the relative deficit
// (v_E - v_B) / v_E over the column height, by the trapezoid rule over the cell centres where
// both profiles are finite and v_E != 0. It needs no threshold: H_c(t) moves with t (for a
// deficit d0 exp(-h / L), H_c = L ln(d0 / t)) while H_f = d0 L does not, and it is linear in
// the profiles, so noise averages out instead of crossing a threshold. Written: values
// funnel_depth_mm, funnel_depth_err_mm (standard error over blocks); extra funnel_depth_kind:
// integral, lower_bound (E and B differ up to the top cell: the funnel goes on above the
// columns) or none.
#pragma once
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"

namespace hopper {

struct CriticalHeight {
  double height = NAN;     // in the unit of the heights given
  bool at_top = false;     // the top cell already exceeds the threshold: a lower bound
};

// H_c from profiles v_E(h_j), v_B(h_j) at increasing cell-centre heights h (rule above).
CriticalHeight critical_height(const std::vector<double>& h, const std::vector<double>& v_e,
                               const std::vector<double>& v_b, double threshold);

// H_f from the same profiles (rule above); NaN with fewer than two usable cells.
double funnel_depth(const std::vector<double>& h, const std::vector<double>& v_e, const std::vector<double>& v_b);

class Columns final : public Observer {
 public:
  explicit Columns(const Scene& s);
  std::string name() const override { return "columns"; }
  void observe(const Sample& s, Actions& out) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;

  static constexpr int kColumns = 5;  // A..E
  // Per-sample cell means of one snapshot, column-major (column * cells + cell); NaN where
  // a column is skipped or a cell held no grain.
  std::vector<double> measure(const Snapshot& snap) const;
  int cells() const { return cells_; }
  bool used(int col) const { return used_[std::size_t(col)]; }

 private:
  struct Strip {  // one physical column (a side of a pair, or E)
    int column;
    double x0, x1;
  };
  double hb_, cell_, threshold_, width_col_;
  int cells_, blocks_;  // cells per column (those below the hopper's top)
  std::vector<double> centre_m_;
  std::vector<Strip> strips_;
  std::vector<bool> used_;
  std::vector<std::string> skipped_;
  std::vector<double> table_;  // sample-major: sample * (kColumns * cells_) + column * cells_ + cell
};

}  // namespace hopper
