// The observers a scene asks for: one line each. Hopper scenes: the outlet flow rate, the
// bulk packing of the settled pile, and the [measure] section's key area, fields and
// columns; every scene: the kinetic energy series.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"

namespace hopper {

// out_dir: the run directory, for observers that write a sidecar file ("" = none: tests).
std::vector<std::unique_ptr<Observer>> make_observers(const Scene& s, const std::string& out_dir);

}  // namespace hopper
