// Runs one of the project's Python tools (hopperplot/) as a child process, so
// plots and movies are a `hopper` subcommand without linking a plotting library.
#pragma once
#include <string>
#include <vector>

namespace hopper {

// Runs `/usr/bin/python3 -m MODULE ARGS...` with PYTHONPATH set to the data folder's
// Python folder (data_dir(), core/resources.hpp), in the current directory, with
// stdin/stdout/stderr inherited. Returns the tool's exit code (128 + signal if it was
// killed); 2 with a hint to run scripts/setup.sh when python3 is missing, 2 naming the
// data folder when the package is not in it or HOPPER_DATA_DIR is wrong (the hopperplot
// package itself exits 2 with the setup hint without matplotlib).
int run_python_tool(const std::string& module, const std::vector<std::string>& args);

}  // namespace hopper
