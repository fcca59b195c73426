// The observers a scene asks for: one line each. Hopper scenes: the outlet flow rate and
// the bulk packing of the settled pile, clogging (clog.detect); every scene: the kinetic
// energy series. `out_dir`: the run directory for sidecar files ("": none).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"

namespace hopper {

std::vector<std::unique_ptr<Observer>> make_observers(const Scene& s, const std::string& out_dir);

}  // namespace hopper
