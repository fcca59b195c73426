#include "run/engines.hpp"

#include <fmt/format.h>

#include "box2d_baseline/box2d_engine.hpp"
#include "engine/dem_engine.hpp"
#include "core/scene_reader.hpp"

namespace hopper {

std::string_view engine_name(Engine e) {
  for (const auto& n : kEngines)
    if (n.engine == e) return n.name;
  return "?";
}

std::optional<Engine> parse_engine(std::string_view name) {
  for (const auto& n : kEngines)
    if (n.name == name) return n.engine;
  return std::nullopt;
}

std::vector<std::string> engine_names() {
  std::vector<std::string> out;
  for (const auto& n : kEngines) out.emplace_back(n.name);
  return out;
}

std::string engine_list(std::string_view sep) {
  std::string out;
  for (const auto& n : kEngines) out += fmt::format("{}{}", out.empty() ? "" : sep, n.name);
  return out;
}

std::unique_ptr<Simulator> make_engine(const Scene& s, Engine e, int threads) {
  if (e == Engine::dem) return std::make_unique<DemEngine>(s, threads);
  // Box2D steps at box2d.dt_s: a finer sample would advance by zero steps.
  if (s.run.sample_interval_s < s.box2d.dt_s)
    throw SceneError(fmt::format("{}: run.sample_interval_s ({:g} s) must be at least box2d.dt_s ({:g} s) for "
                                 "--engine box2d; set box2d.dt_s smaller or sample less often",
                                 s.source, s.run.sample_interval_s, s.box2d.dt_s));
  return make_box2d_engine(s);
}

std::unique_ptr<Simulator> make_engine(const Scene& s, const std::string& name, int threads) {
  const auto e = parse_engine(name);
  if (!e) throw SceneError(fmt::format("--engine: '{}' is not one of {}", name, engine_list(", ")));
  return make_engine(s, *e, threads);
}

}  // namespace hopper
