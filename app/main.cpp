// The `hopper` command: the subcommands of app/commands.hpp, their errors as exit codes.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/cli_errors.hpp"
#include "app/commands.hpp"
#include "core/cpu_budget.hpp"
#include "core/input_error.hpp"
#include "core/simulator.hpp"
#include "run/run.hpp"
#include "version.hpp"

using namespace hopper;

int main(int argc, char** argv) {
  exec_with_bounded_omp_spin(argv);  // brief OpenMP spins, then sleep (core/cpu_budget.hpp); returns when already set
  CLI::App app{"hopper: DEM of bidisperse granular flow through a 2D hopper"};
  app.set_version_flag("--version", fmt::format("hopper {} ({})", kVersion, kGitDescribe));
  app.require_subcommand(1);
  Commands commands;
  for (auto add : {add_run, add_clog, add_clog_study, add_fill, add_check, add_tradeoff, add_clog_tradeoff, add_sweep,
                   add_export, add_import, add_params, add_movie, add_plot, add_compare, add_paths})
    add(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::report_parse_error(app, e, argc, argv);
  }
  try {
    for (const auto& c : commands)
      if (*c.sub) return c.run();
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const Interrupted& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 130;
  } catch (const SimulationError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 0;
}
