// Kinetic energy (translational + rotational, J) of the active grains at each measured
// sample, from the snapshot (core/snapshot.hpp: the one definition, both engines).
#pragma once
#include <vector>

#include "core/binary_io.hpp"
#include "observer.hpp"

namespace hopper {

class KineticEnergy final : public Observer {
 public:
  std::string name() const override { return "kinetic_energy"; }
  void observe(const Sample& s, Actions&) override {
    if (is_measured(s.phase)) series_.push_back(kinetic_energy(s.snap));
  }
  void save(std::ostream& o) const override { bin::put_vec(o, series_); }
  void load(std::istream& in) override { bin::get_vec(in, series_); }
  void write(Measurement& m) const override { m.series["kinetic_energy"] = {"J", series_}; }

 private:
  std::vector<double> series_;
};

}  // namespace hopper
