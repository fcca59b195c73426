#include "columns.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/binary_io.hpp"
#include "disk_area.hpp"
#include "profile_stats.hpp"
#include "stats.hpp"

namespace hopper {
namespace {
constexpr const char* kNames[Columns::kColumns] = {"A", "B", "C", "D", "E"};
constexpr int kB = 1, kE = 4;

// Per cell, the mean of a sample-major table's finite entries over samples [lo, hi).
std::vector<double> block_profile(const std::vector<double>& t, std::size_t width, std::size_t offset, int cells,
                                  std::size_t lo, std::size_t hi) {
  std::vector<double> p(std::size_t(cells), NAN);
  for (int j = 0; j < cells; ++j) {
    double s = 0;
    int n = 0;
    for (std::size_t k = lo; k < hi; ++k) {
      const double v = t[k * width + offset + std::size_t(j)];
      if (std::isfinite(v)) s += v, ++n;
    }
    if (n > 0) p[std::size_t(j)] = s / n;
  }
  return p;
}
}  // namespace

CriticalHeight critical_height(const std::vector<double>& h, const std::vector<double>& v_e,
                               const std::vector<double>& v_b, double threshold) {
  CriticalHeight out;
  bool have_above = false;
  double h_above = 0, g_above = 0;
  for (std::size_t j = h.size(); j-- > 0;) {
    if (!std::isfinite(v_e[j]) || !std::isfinite(v_b[j])) continue;
    const double g = std::abs(v_e[j] - v_b[j]) - threshold * std::abs(v_e[j]);
    if (g > 0) {
      if (!have_above) {
        out.height = h[j], out.at_top = true;
      } else {
        out.height = h[j] + (h_above - h[j]) * g / (g - g_above);  // g_above <= 0 < g
      }
      return out;
    }
    have_above = true, h_above = h[j], g_above = g;
  }
  if (have_above) out.height = 0;  // uniform down to the baffles
  return out;
}

double funnel_depth(const std::vector<double>& h, const std::vector<double>& v_e, const std::vector<double>& v_b) {
  double sum = 0, h_prev = 0, d_prev = 0;
  int used = 0;
  for (std::size_t j = 0; j < h.size(); ++j) {
    if (!std::isfinite(v_e[j]) || !std::isfinite(v_b[j]) || v_e[j] == 0) continue;
    const double d = (v_e[j] - v_b[j]) / v_e[j];
    if (used++ > 0) sum += 0.5 * (d + d_prev) * (h[j] - h_prev);
    h_prev = h[j], d_prev = d;
  }
  return used >= 2 ? sum : NAN;
}

Columns::Columns(const Scene& s)
    : hb_(s.hopper.baffle_height_m),
      cell_(s.measure.column_cell_m),
      threshold_(s.measure.critical_height_threshold),
      width_col_(s.measure.column_width_m),
      blocks_(int(s.run.block_count)),
      used_(kColumns, false) {
  const auto& m = s.measure;
  const int planned = std::max(1, int(std::floor(m.column_height_m / m.column_cell_m + 1e-9)));
  cells_ = 0;
  while (cells_ < planned && hb_ + (cells_ + 1) * cell_ <= s.hopper.height_m + 1e-12) ++cells_;
  if (cells_ < planned)
    skipped_.push_back(fmt::format("cells above the hopper top ({:g} mm): {} of {}", s.hopper.height_m * 1e3,
                                   planned - cells_, planned));
  const double axis = 0.5 * s.hopper.width_m, w = m.column_width_m;
  for (int c = 0; c < kColumns; ++c) {
    const double d = m.column_centre_m[c];
    centre_m_.push_back(d);
    const double lo = axis - d - 0.5 * w, hi = axis + d + 0.5 * w;
    if (cells_ == 0 || lo < -1e-12 || hi > s.hopper.width_m + 1e-12) {
      skipped_.push_back(fmt::format("{}: centre {:g} mm from the axis does not fit in the {:g} mm hopper", kNames[c],
                                     d * 1e3, s.hopper.width_m * 1e3));
      continue;
    }
    used_[std::size_t(c)] = true;
    strips_.push_back({c, axis - d - 0.5 * w, axis - d + 0.5 * w});
    if (d > 0.5 * w) strips_.push_back({c, axis + d - 0.5 * w, axis + d + 0.5 * w});  // the mirror, unless they overlap
  }
}

std::vector<double> Columns::measure(const Snapshot& g) const {
  const std::size_t n = std::size_t(kColumns) * std::size_t(cells_);
  std::vector<double> a(n, 0.0), av(n, 0.0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!g.active[i]) continue;
    const double x = g.x[i], y = g.y[i], r = g.radius[i];
    if (y + r <= hb_) continue;
    const int j0 = std::max(0, int(std::floor((y - r - hb_) / cell_)));
    const int j1 = std::min(cells_ - 1, int(std::floor((y + r - hb_) / cell_)));
    if (j0 > j1) continue;
    for (const Strip& st : strips_) {
      if (x + r <= st.x0 || x - r >= st.x1) continue;
      for (int j = j0; j <= j1; ++j) {
        const double y0 = hb_ + j * cell_;
        const double area = disk_rect_area(x, y, r, st.x0, y0, st.x1, y0 + cell_);
        if (area <= 0) continue;
        const std::size_t c = std::size_t(st.column) * std::size_t(cells_) + std::size_t(j);
        a[c] += area, av[c] += area * g.vy[i];
      }
    }
  }
  for (std::size_t c = 0; c < n; ++c) av[c] = a[c] > 0 ? av[c] / a[c] : NAN;
  return av;
}

void Columns::observe(const Sample& s, Actions&) {
  if (!is_measured(s.phase) || strips_.empty()) return;
  const std::vector<double> v = measure(s.snap);
  table_.insert(table_.end(), v.begin(), v.end());
}

void Columns::save(std::ostream& o) const { bin::put_vec(o, table_); }
void Columns::load(std::istream& in) { bin::get_vec(in, table_); }

void Columns::write(Measurement& m) const {
  const std::size_t width = std::size_t(kColumns) * std::size_t(cells_);
  std::vector<double> h;
  for (int j = 0; j < cells_; ++j) h.push_back((j + 0.5) * cell_ * 1e3);
  if (width > 0 && !table_.empty()) {
    for (int c = 0; c < kColumns; ++c) {
      if (!used_[std::size_t(c)]) continue;
      std::vector<double> sub;  // this column's part of each sample
      for (std::size_t k = 0; k < table_.size() / width; ++k) {
        const auto* row = table_.data() + k * width + std::size_t(c) * std::size_t(cells_);
        sub.insert(sub.end(), row, row + cells_);
      }
      m.profiles[std::string("vy_") + kNames[c]] =
          table_profile(sub, std::size_t(cells_), blocks_, h, "height", "mm", "m/s");
    }
  }
  double hc = NAN, hc_err = NAN, hf = NAN, hf_err = NAN;
  bool at_top = false;
  if (used_[kB] && used_[kE] && !table_.empty()) {
    const auto& pe = m.profiles.at("vy_E").mean;
    const auto& pb = m.profiles.at("vy_B").mean;
    const CriticalHeight c = critical_height(h, pe, pb, threshold_);
    hc = c.height, at_top = c.at_top;
    hf = funnel_depth(h, pe, pb);
    const std::size_t ns = table_.size() / width;
    std::vector<double> hc_block, hf_block;
    for (int b = 0; b < blocks_ && ns >= std::size_t(blocks_); ++b) {
      const std::size_t lo = ns * std::size_t(b) / std::size_t(blocks_), hi = ns * std::size_t(b + 1) / std::size_t(blocks_);
      const auto e = block_profile(table_, width, std::size_t(kE) * std::size_t(cells_), cells_, lo, hi);
      const auto bb = block_profile(table_, width, std::size_t(kB) * std::size_t(cells_), cells_, lo, hi);
      if (const double x = critical_height(h, e, bb, threshold_).height; std::isfinite(x)) hc_block.push_back(x);
      if (const double f = funnel_depth(h, e, bb); std::isfinite(f)) hf_block.push_back(f);
    }
    hc_err = mean_and_stderr(hc_block).stderr_, hf_err = mean_and_stderr(hf_block).stderr_;
  }
  // What the number is: a crossing, a lower bound (no error bar: every block is at the top
  // too, and 0 would read as exact), E and B alike down to the baffles, or none and why.
  std::string kind = "crossing", note;
  if (!used_[kB] || !used_[kE]) {
    kind = "none", note = "needs columns B and E inside the hopper";
  } else if (table_.empty()) {
    kind = "none", note = "no measured sample";
  } else if (!std::isfinite(hc)) {
    kind = "none", note = "no cell where columns E and B both held grains";
  } else if (at_top) {
    kind = "lower_bound", hc_err = NAN;
    note = fmt::format("E and B differ up to the top cell: H_c >= {:g} mm, a lower bound (taller columns, "
                       "measure.column_height_mm, or a fuller pile find the crossing)", hc);
  } else if (hc == 0) {
    kind = "uniform", note = "E and B agree down to the baffles (H_c = 0)";
  } else if (!std::isfinite(hc_err)) {
    note = "fewer than 2 blocks gave an H_c: no error bar";
  }
  m.values["critical_height_mm"] = hc;
  m.values["critical_height_err_mm"] = hc_err;
  m.values["funnel_depth_mm"] = hf;
  m.values["funnel_depth_err_mm"] = hf_err;
  // Where E and B differ up to the top cell the funnel reaches above the columns: H_f counts
  // only its part inside them, a lower bound (the reduced pile's crater, where B even turns up).
  m.extra["funnel_depth_kind"] = !std::isfinite(hf) ? "none" : at_top ? "lower_bound" : "integral";
  m.extra["critical_height_at_top"] = at_top;
  m.extra["critical_height_kind"] = kind;
  if (!note.empty()) m.extra["critical_height_note"] = note;
  std::vector<double> centres;
  for (double d : centre_m_) centres.push_back(d * 1e3);
  m.extra["centres_mm_from_axis"] = centres;
  m.extra["width_mm"] = width_col_ * 1e3;
  m.extra["cell_mm"] = cell_ * 1e3;
  m.extra["threshold"] = threshold_;
  m.extra["skipped"] = skipped_;
}

}  // namespace hopper
