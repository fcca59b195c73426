// The engines behind `--engine`, a sweep's `engines` and the studies: the one list of
// their names (kEngines), parsed once where a name comes in and named from the enum.
#pragma once
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace hopper {

enum class Engine { dem, box2d };

struct EngineName {
  Engine engine;
  std::string_view name;  // as on the command line, in sweep files and in results ("engine")
};
inline constexpr std::array<EngineName, 2> kEngines = {{{Engine::dem, "dem"}, {Engine::box2d, "box2d"}}};

std::string_view engine_name(Engine e);
std::optional<Engine> parse_engine(std::string_view name);
std::vector<std::string> engine_names();         // {"dem", "box2d"}
std::string engine_list(std::string_view sep);  // "dem, box2d" with sep ", "

std::unique_ptr<Simulator> make_engine(const Scene& s, Engine e, int threads);
// By name: throws SceneError "--engine: 'x' is not one of dem, box2d" for another name.
std::unique_ptr<Simulator> make_engine(const Scene& s, const std::string& name, int threads);

}  // namespace hopper
