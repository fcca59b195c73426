// Quantities derived from a scene, listed once for `hopper check` and the results file.
#pragma once
#include <string>
#include <vector>

#include "core/scene.hpp"

namespace hopper {

struct Derived {
  std::string name;
  double value;
  std::string unit;
  std::string doc;
};

std::vector<Derived> derived_quantities(const Scene& s);

}  // namespace hopper
