// The observers a scene asks for: one line each. Hopper scenes: the outlet flow rate and
// the bulk packing of the settled pile; every scene: the kinetic energy series.
#pragma once
#include <memory>
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"

namespace hopper {

std::vector<std::unique_ptr<Observer>> make_observers(const Scene& s);

}  // namespace hopper
