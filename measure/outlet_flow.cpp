#include "outlet_flow.hpp"

#include "core/binary_io.hpp"

namespace hopper {

double OutletFlowCounter::update(const Snapshot& s) {
  const std::size_t n = s.size();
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
      if (above_[k]) mass += s.mass[k];  // went down through the outlet, then was recycled
      generation_[k] = s.generation[k];
    } else if (above_[k] && !above) {
      mass += s.mass[k];
    } else if (!above_[k] && above) {
      mass -= s.mass[k];  // came back up through the outlet
    }
    above_[k] = above;
  }
  return mass;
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

}  // namespace hopper
