// What the scene commands share (app/commands.hpp): their options, the scene they load,
// the readable-input check and the stop flag of SIGINT/SIGTERM.
#include <fmt/format.h>

#include "app/cli_errors.hpp"
#include "app/commands.hpp"
#include "app/input_checks.hpp"
#include "core/cpu_budget.hpp"
#include "core/scene_diff.hpp"
#include "core/scene_params.hpp"
#include "core/scene_reader.hpp"
#include "run/engines.hpp"

namespace hopper {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

}  // namespace

void add_scene_options(CLI::App* sub, SceneArgs& a, bool runs) {
  // --seed takes scene.seed's range, so the command line and the scene file agree.
  const ParamSpec& seed = *find_param("scene", "seed");
  sub->add_option("scene", a.scene_path, "the scene file (TOML) to " + sub->get_name())->required();
  sub->add_option("--set", a.sets, "override a parameter: section.key=value (repeatable)");
  sub->add_option_function<std::int64_t>(
         "--seed", [&a](const std::int64_t& v) { a.seed = v; }, "random seed (overrides scene.seed)")
      ->check(cli::integer_in(std::int64_t(seed.lo), std::int64_t(seed.hi)));
  if (!runs) return;
  sub->add_option("--out", a.out, "output folder (default out/<scene name>)");
  sub->add_option_function<int>(
         "--threads",
         [&a](const int& v) {  // never more threads than CPUs (issue 22): lowered with a note
           std::string note;
           a.threads = usable_threads(v, cpu_budget(), &note);
           if (!note.empty()) fmt::print(stderr, "{}\n", note);
         },
         "OpenMP threads (results are identical for any count; at most the CPUs this process may use)")
      ->check(cli::integer_in(1, 256));
  sub->add_option("--engine", a.engine, fmt::format("{} (default) or {}", engine_name(Engine::dem),
                                                     engine_name(Engine::box2d)))
      ->check(cli::one_of(engine_names()));
  sub->add_flag("--quiet", a.quiet, "no progress output");
}

std::vector<std::string> overrides(const SceneArgs& a) {
  auto ov = a.sets;
  if (a.seed) ov.push_back(fmt::format("scene.seed={}", *a.seed));
  return ov;
}

Scene load_scene(const SceneArgs& a) { return read_scene(a.scene_path, overrides(a)); }

std::string override_changes(const SceneArgs& a, const Scene& s) {
  if (overrides(a).empty()) return "";
  return changes_text(scene_differences(read_scene(a.scene_path), s));
}

void require_readable(const std::string& option, const std::string& path, std::string_view noun,
                      std::string_view missing) {
  auto why = unreadable_reason(path, noun);
  if (why == "no such file") why = missing;
  if (!why.empty()) throw SceneError(fmt::format("{} {}: {}", option, path, why));
}

const volatile std::sig_atomic_t* stop_flag() { return &g_stop; }

const volatile std::sig_atomic_t* stop_on_signals(bool term) {
  std::signal(SIGINT, on_signal);
  if (term) std::signal(SIGTERM, on_signal);
  return &g_stop;
}

}  // namespace hopper
