// The subcommands of `hopper`, one add_* per subcommand, each in the app/cmd_<group>.cpp of
// its group: it declares the subcommand's options on `app` and appends what runs it.
// main() adds them in the order `hopper --help` lists them, parses, and runs the one given
// (its exceptions become the exit codes of README "Exit codes").
#pragma once
#include <CLI/CLI.hpp>
#include <csignal>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.hpp"

namespace hopper {

struct Command {
  CLI::App* sub;
  std::function<int()> run;  // the exit code
};
using Commands = std::vector<Command>;

// The options a scene command shares: the scene and its overrides, and for commands that
// run it the output folder, threads, engine and progress.
struct SceneArgs {
  std::string scene_path, out, pile, engine = "dem";
  std::vector<std::string> sets;
  std::optional<std::int64_t> seed;  // unset: the scene's own scene.seed
  int threads = 1;
  bool quiet = false;
};
void add_scene_options(CLI::App* sub, SceneArgs& a, bool runs);
std::vector<std::string> overrides(const SceneArgs& a);  // --set, then --seed as scene.seed
Scene load_scene(const SceneArgs& a);
// What the overrides change in `s` against its scene file alone ("hopper.outlet_mm: 30 -> 20,
// scene.seed: 1 -> 3"; "" when they change nothing).
std::string override_changes(const SceneArgs& a, const Scene& s);

// An input file named on the command line must be readable before any work starts.
// `option` opens the message: "--pile" for "--pile X: no such file", "--resume:" for a file
// the option implies ("--resume: OUT/checkpoint.bin: no checkpoint to resume from").
void require_readable(const std::string& option, const std::string& path, std::string_view noun,
                      std::string_view missing = "no such file");

// Set by SIGINT (and SIGTERM when `term`) once the handlers are installed: the run
// checkpoints and stops (exit code 130).
const volatile std::sig_atomic_t* stop_on_signals(bool term = true);
const volatile std::sig_atomic_t* stop_flag();  // the same flag, no handler installed

void add_run(CLI::App& app, Commands& out);         // cmd_run.cpp
void add_clog(CLI::App& app, Commands& out);        // cmd_run.cpp
void add_fill(CLI::App& app, Commands& out);        // cmd_run.cpp
void add_check(CLI::App& app, Commands& out);       // cmd_run.cpp
void add_clog_study(CLI::App& app, Commands& out);  // cmd_study.cpp
void add_tradeoff(CLI::App& app, Commands& out);    // cmd_study.cpp
void add_clog_tradeoff(CLI::App& app, Commands& out);  // cmd_study.cpp
void add_sweep(CLI::App& app, Commands& out);       // cmd_sweep.cpp
void add_export(CLI::App& app, Commands& out);      // cmd_lammps.cpp
void add_import(CLI::App& app, Commands& out);      // cmd_lammps.cpp
void add_params(CLI::App& app, Commands& out);      // cmd_params.cpp
void add_paths(CLI::App& app, Commands& out);       // cmd_params.cpp
void add_movie(CLI::App& app, Commands& out);       // cmd_tools.cpp
void add_plot(CLI::App& app, Commands& out);        // cmd_tools.cpp
void add_compare(CLI::App& app, Commands& out);     // cmd_tools.cpp

}  // namespace hopper
