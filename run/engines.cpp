#include "run/engines.hpp"

#include <fmt/format.h>

#include "box2d_baseline/box2d_engine.hpp"
#include "engine/dem_engine.hpp"
#include "core/scene_reader.hpp"

namespace hopper {

std::unique_ptr<Simulator> make_engine(const Scene& s, const std::string& name, int threads) {
  if (name == "dem") return std::make_unique<DemEngine>(s, threads);
  if (name == "box2d") {
    // Box2D steps at box2d.dt_s: a finer sample would advance by zero steps.
    if (s.run.sample_interval_s < s.box2d.dt_s)
      throw SceneError(fmt::format("{}: run.sample_interval_s ({:g} s) must be at least box2d.dt_s ({:g} s) for "
                                   "--engine box2d; set box2d.dt_s smaller or sample less often",
                                   s.source, s.run.sample_interval_s, s.box2d.dt_s));
    return make_box2d_engine(s);
  }
  throw SceneError("--engine: '" + name + "' is not one of dem, box2d");
}

}  // namespace hopper
