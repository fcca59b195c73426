// The engines behind `--engine`: one name each.
#pragma once
#include <memory>
#include <string>

#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace hopper {

std::unique_ptr<Simulator> make_engine(const Scene& s, const std::string& name, int threads);

}  // namespace hopper
