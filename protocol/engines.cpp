#include "engines.hpp"

#include "box2d_baseline/box2d_engine.hpp"
#include "engine/dem_engine.hpp"
#include "engine/scene_reader.hpp"

namespace hopper {

std::unique_ptr<Simulator> make_engine(const Scene& s, const std::string& name, int threads) {
  if (name == "dem") return std::make_unique<DemEngine>(s, threads);
  if (name == "box2d") return make_box2d_engine(s);
  throw SceneError("--engine: '" + name + "' is not one of dem, box2d");
}

}  // namespace hopper
