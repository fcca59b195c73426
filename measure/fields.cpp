#include "fields.hpp"

#include <algorithm>
#include <cmath>

#include "core/binary_io.hpp"
#include "disk_area.hpp"
#include "io/fields_io.hpp"
#include "structure.hpp"

namespace hopper {

double grain_force_scalar(const Snapshot& g, std::size_t i, ForceScalar scalar) {
  if (scalar == ForceScalar::sum_all_contacts) return g.f_sum[i];
  const std::uint32_t n = g.n_grain_contacts[i];
  if (!std::isfinite(g.f_grain_sum[i])) return NAN;  // a replayed dump: no per-contact forces
  return n > 0 ? g.f_grain_sum[i] / double(n) : 0.0;
}

const char* force_scalar_name(ForceScalar scalar) {
  return scalar == ForceScalar::sum_all_contacts ? "sum_all_contacts" : "mean_grain_contact";
}

Fields::Fields(const Scene& s, std::string out_dir)
    : out_dir_(std::move(out_dir)),
      width_(s.hopper.width_m),
      height_(s.hopper.height_m),
      cell_(s.measure.field_cell_m),
      force_unit_(s.small_mass() * s.gravity.effective()),
      force_scalar_(s.measure.force_scalar),
      structure_(s.measure.structure),
      nx_(std::max(1, int(std::ceil(s.hopper.width_m / s.measure.field_cell_m - 1e-9)))),
      ny_(std::max(1, int(std::ceil(s.hopper.height_m / s.measure.field_cell_m - 1e-9)))),
      blocks_(int(s.run.block_count)),
      planned_(std::max<std::int64_t>(1, std::llround(s.run.duration_s / s.run.sample_interval_s))),
      block_samples_(std::size_t(blocks_), 0),
      a_(std::size_t(blocks_) * cells(), 0.0),
      avy_(std::size_t(blocks_) * cells(), 0.0),
      avx_(cells(), 0.0),
      af_(cells(), 0.0),
      psi6_sum_(structure_ ? cells() : 0, 0.0),
      psi6_n_(structure_ ? cells() : 0, 0.0) {}

double Fields::cell_area(int ix, int iy) const {
  const double w = std::min(cell_, width_ - ix * cell_), h = std::min(cell_, height_ - iy * cell_);
  return std::max(w, 0.0) * std::max(h, 0.0);
}

void Fields::observe(const Sample& s, Actions&) {
  if (!is_measured(s.phase)) return;
  const std::size_t b = std::size_t(std::min<std::int64_t>(blocks_ - 1, std::int64_t(samples_) * blocks_ / planned_));
  ++samples_, ++block_samples_[b];
  double* a = a_.data() + b * cells();
  double* avy = avy_.data() + b * cells();
  const Snapshot& g = s.snap;
  const double fnorm = force_unit_ > 0 ? 1.0 / force_unit_ : 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!g.active[i]) continue;
    const double x = g.x[i], y = g.y[i], r = g.radius[i];
    const int ix0 = std::max(0, int(std::floor((x - r) / cell_))), ix1 = std::min(nx_ - 1, int(std::floor((x + r) / cell_)));
    const int iy0 = std::max(0, int(std::floor((y - r) / cell_))), iy1 = std::min(ny_ - 1, int(std::floor((y + r) / cell_)));
    const double f = grain_force_scalar(g, i, force_scalar_) * fnorm;
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const double x0 = ix * cell_, y0 = iy * cell_;
        const double area = disk_rect_area(x, y, r, x0, y0, std::min(x0 + cell_, width_), std::min(y0 + cell_, height_));
        if (area <= 0) continue;
        const std::size_t c = std::size_t(iy) * std::size_t(nx_) + std::size_t(ix);
        a[c] += area, avy[c] += area * g.vy[i], avx_[c] += area * g.vx[i], af_[c] += area * f;
      }
  }
  if (!structure_) return;
  const GrainStructure st = grain_structure(g);  // the rules of measure/structure.hpp
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!g.active[i]) continue;
    const int ix = int(std::floor(g.x[i] / cell_)), iy = int(std::floor(g.y[i] / cell_));
    if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) continue;  // a centre outside the hopper
    const std::size_t c = std::size_t(iy) * std::size_t(nx_) + std::size_t(ix);
    psi6_sum_[c] += std::abs(st.psi6[i]), psi6_n_[c] += 1;
  }
}

FieldArrays Fields::arrays() const {
  FieldArrays o;
  o.nx = nx_, o.ny = ny_, o.cell_m = cell_, o.samples = samples_;
  const std::size_t n = cells();
  for (auto* v : {&o.packing, &o.vx_m_s, &o.vy_m_s, &o.force_mS_gstar, &o.packing_stderr, &o.vy_stderr_m_s})
    v->assign(n, NAN);
  std::vector<double> pb, vb;
  for (std::size_t c = 0; c < n; ++c) {
    const double area_c = cell_area(int(c % std::size_t(nx_)), int(c / std::size_t(nx_)));
    double a = 0, avy = 0;
    pb.clear(), vb.clear();
    for (std::size_t b = 0; b < std::size_t(blocks_); ++b) {
      const double ab = a_[b * n + c], vyb = avy_[b * n + c];
      a += ab, avy += vyb;
      if (block_samples_[b] == 0) continue;
      pb.push_back(ab / (double(block_samples_[b]) * area_c));
      if (ab > 0) vb.push_back(vyb / ab);
    }
    if (samples_ > 0) o.packing[c] = a / (double(samples_) * area_c);
    if (a > 0) o.vx_m_s[c] = avx_[c] / a, o.vy_m_s[c] = avy / a, o.force_mS_gstar[c] = af_[c] / a;
    auto stderr_of = [](const std::vector<double>& v) {
      if (v.size() < 2) return double(NAN);
      double m = 0, s2 = 0;
      for (double x : v) m += x;
      m /= double(v.size());
      for (double x : v) s2 += (x - m) * (x - m);
      return std::sqrt(s2 / double(v.size() - 1) / double(v.size()));
    };
    o.packing_stderr[c] = stderr_of(pb), o.vy_stderr_m_s[c] = stderr_of(vb);
  }
  if (structure_) {
    o.psi6_local.assign(n, NAN);
    for (std::size_t c = 0; c < n; ++c)
      if (psi6_n_[c] > 0) o.psi6_local[c] = psi6_sum_[c] / psi6_n_[c];
  }
  return o;
}

void Fields::save(std::ostream& o) const {
  bin::put(o, samples_);
  bin::put_vec(o, block_samples_);
  for (const auto* v : {&a_, &avy_, &avx_, &af_}) bin::put_vec(o, *v);
  if (structure_) bin::put_vec(o, psi6_sum_), bin::put_vec(o, psi6_n_);  // absent otherwise: old bytes
}

void Fields::load(std::istream& in) {
  bin::get(in, samples_);
  bin::get_vec(in, block_samples_);
  for (auto* v : {&a_, &avy_, &avx_, &af_}) bin::get_vec(in, *v);
  if (structure_) {
    bin::get_vec(in, psi6_sum_), bin::get_vec(in, psi6_n_);
    if (psi6_sum_.size() != cells() || psi6_n_.size() != cells())
      throw std::runtime_error("fields: the checkpoint's psi6 grid differs from the scene's");
  }
  if (block_samples_.size() != std::size_t(blocks_) || avx_.size() != cells() || a_.size() != blocks_ * cells())
    throw std::runtime_error("fields: the checkpoint's grid or block count differs from the scene's");
}

void Fields::write(Measurement& m) const {
  if (samples_ == 0) return;
  const FieldArrays f = arrays();
  std::vector<const std::vector<double>*> arrays{&f.packing,        &f.vx_m_s,         &f.vy_m_s,
                                                 &f.force_mS_gstar, &f.packing_stderr, &f.vy_stderr_m_s};
  if (structure_) arrays.push_back(&f.psi6_local);
  if (!out_dir_.empty()) write_fields_file(out_dir_ + "/" + kFile, arrays);
  m.extra["file"] = out_dir_.empty() ? "" : kFile;
  m.extra["nx"] = nx_;
  m.extra["ny"] = ny_;
  m.extra["x0_mm"] = 0.0;
  m.extra["y0_mm"] = 0.0;
  m.extra["cell_mm"] = cell_ * 1e3;
  m.extra["arrays"] = {"packing_fraction", "vx_m_s", "vy_m_s", "force_mS_gstar", "packing_fraction_stderr",
                       "vy_m_s_stderr"};
  if (structure_) {
    m.extra["arrays"].push_back("psi6_local");
    m.extra["psi6_definition"] =
        "per cell, the mean |psi_6,i| (measure/structure.hpp: neighbours within 1.2 (r_i + r_j)) of the active "
        "grains whose centres lie in the cell, over all measured samples: sum |psi_6,i| / number of (sample, grain) "
        "pairs; NaN where no centre ever was";
  }
  m.extra["samples"] = samples_;
  m.extra["force_scalar"] = force_scalar_name(force_scalar_);
  m.extra["force_definition"] =
      force_scalar_ == ForceScalar::sum_all_contacts
          ? "area-weighted time average over the grains covering the cell of each grain's f_sum (sum of the "
            "magnitudes of its grain and wall contact forces) / (m_S g*)"
          : "area-weighted time average over the grains covering the cell of each grain's mean grain-grain contact "
            "force magnitude (f_grain_sum / n_grain_contacts, walls left out; 0 for a grain without grain-grain "
            "contacts) / (m_S g*)";
}

}  // namespace hopper
