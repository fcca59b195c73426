// Runs one of the project's Python tools (scripts/<package>/) as a child process, so
// plots and movies are a `hopper` subcommand without linking a plotting library.
#pragma once
#include <string>
#include <vector>

namespace hopper {

// Runs `/usr/bin/python3 -m MODULE ARGS...` with PYTHONPATH set to the source tree's
// scripts/ folder (kSourceDir, configured by CMake), in the current directory, with
// stdin/stdout/stderr inherited. Returns the tool's exit code (128 + signal if it was
// killed); 2 with a hint to run scripts/setup.sh when python3 or the scripts folder is
// missing (the hopperplot package itself exits 2 with that hint without matplotlib).
int run_python_tool(const std::string& module, const std::vector<std::string>& args);

}  // namespace hopper
