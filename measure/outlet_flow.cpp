#include "outlet_flow.hpp"

#include "core/binary_io.hpp"
#include "stats.hpp"

namespace hopper {

double OutletFlowCounter::update(const Snapshot& s) {
  const std::size_t n = s.size();
  last_grains_ = 0;
  if (first_ || above_.size() != n) {
    above_.resize(n), generation_.resize(n);
    for (std::size_t k = 0; k < n; ++k) above_[k] = s.active[k] && s.y[k] >= hb_, generation_[k] = s.generation[k];
    first_ = false;
    return 0.0;
  }
  double mass = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const bool above = s.active[k] && s.y[k] >= hb_;
    if (s.generation[k] != generation_[k]) {
      if (above_[k]) mass += s.mass[k], ++last_grains_;  // went down through the outlet, then was recycled
      generation_[k] = s.generation[k];
    } else if (above_[k] && !above) {
      mass += s.mass[k], ++last_grains_;
    } else if (!above_[k] && above) {
      mass -= s.mass[k], --last_grains_;  // came back up through the outlet
    }
    above_[k] = above;
  }
  return mass;
}

void OutletFlowCounter::resync(const Snapshot& s, std::span<const std::uint32_t> ids) {
  if (first_) return;
  for (const std::uint32_t k : ids) {
    if (k >= above_.size()) continue;
    above_[k] = s.active[k] && s.y[k] >= hb_, generation_[k] = s.generation[k];
  }
}

void OutletFlowCounter::save(std::ostream& o) const {
  bin::put(o, std::uint8_t(first_));
  bin::put_vec(o, above_);
  bin::put_vec(o, generation_);
}

void OutletFlowCounter::load(std::istream& in) {
  std::uint8_t f = 0;
  bin::get(in, f);
  first_ = f != 0;
  bin::get_vec(in, above_);
  bin::get_vec(in, generation_);
}

OutletFlow::OutletFlow(const Scene& s)
    : counter_(s.hopper.baffle_height_m), m_small_(s.small_mass()), blocks_(int(s.run.block_count)) {}

void OutletFlow::begin_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::open) counter_.update(snap);  // the first snapshot: who is above the outlet
}

void OutletFlow::observe(const Sample& s, Actions&) {
  const double mass = counter_.update(s.snap);
  if (s.phase == PhaseKind::transient) transient_rate_.push_back(mass / m_small_ / s.dt_s);
  if (!is_measured(s.phase)) return;
  rate_.push_back(mass / m_small_ / s.dt_s);
  mass_out_kg_ += mass;
}

void OutletFlow::on_edit(const Snapshot& after, std::span<const std::uint32_t> ids) { counter_.resync(after, ids); }

void OutletFlow::save(std::ostream& o) const {
  counter_.save(o);
  bin::put_vec(o, rate_), bin::put_vec(o, transient_rate_);
  bin::put(o, mass_out_kg_);
}

void OutletFlow::load(std::istream& in) {
  counter_.load(in);
  bin::get_vec(in, rate_), bin::get_vec(in, transient_rate_);
  bin::get(in, mass_out_kg_);
}

const std::vector<double>* OutletFlow::series_data(const std::string& key) const {
  if (key == "flow_rate") return &rate_;
  if (key == "transient_flow_rate") return &transient_rate_;
  return nullptr;
}

void OutletFlow::write(Measurement& m) const {
  const BlockEstimate b = block_average(rate_, blocks_);
  const bool clogged = !rate_.empty() && mass_out_kg_ <= 0;
  m.estimates["flow_rate"] = {b.mean, b.stderr_, "m_S/s", b.blocks, b.first_half, b.second_half,
                              b.steady && !clogged};
  m.series["flow_rate"] = {"m_S/s", rate_};
  m.values["flow_rate_kg_per_s"] = b.mean * m_small_;
  m.values["mass_out_kg"] = mass_out_kg_;
  m.values["clogged"] = clogged ? 1 : 0;
}

}  // namespace hopper
