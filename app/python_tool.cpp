#include "python_tool.hpp"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/input_error.hpp"
#include "core/resources.hpp"

extern char** environ;

namespace hopper {
namespace {

constexpr const char* kPython = "/usr/bin/python3";

// Spawns argv[0] with `environ` plus PYTHONPATH and HOPPER_EXE (this executable: the
// figures that need a C++ measurement call it, e.g. `export structure`); returns its exit status (128 + signal),
// or -1 when it could not be started.
int spawn_and_wait(const std::vector<std::string>& argv, const std::string& pythonpath) {
  std::vector<std::string> env_strings{"PYTHONPATH=" + pythonpath};
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) env_strings.push_back("HOPPER_EXE=" + self.string());
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0 && (ec || std::strncmp(*e, "HOPPER_EXE=", 11) != 0))
      env_strings.emplace_back(*e);
  std::vector<char*> envp, args;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_copy = argv;
  for (auto& s : argv_copy) args.push_back(s.data());
  args.push_back(nullptr);

  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), envp.data());
  if (rc != 0) return errno = rc, -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace

int run_python_tool(const std::string& module, const std::vector<std::string>& args) {
  const std::string hint = "run `bash scripts/setup.sh` (installs python3, python3-matplotlib, ffmpeg)";
  if (access(kPython, X_OK) != 0) {
    fmt::print(stderr, "error: {} not found; {}\n", kPython, hint);
    return 2;
  }
  DataDir data;
  try {  // no throw out of here: main's handlers do not cover this subcommand
    data = data_dir();
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  }
  const std::filesystem::path& scripts = data.python;
  const std::string package = module.substr(0, module.find('.'));
  std::error_code ec;
  if (!std::filesystem::is_directory(scripts / package, ec)) {
    fmt::print(stderr, "error: {}: the Python package '{}' is missing (data folder: {}, {}; "
               "set HOPPER_DATA_DIR to an installed share/hopper or a source tree)\n",
               (scripts / package).string(), package, data.root.string(), data.origin);
    return 2;
  }
  std::vector<std::string> argv{kPython, "-m", module};
  argv.insert(argv.end(), args.begin(), args.end());
  const int rc = spawn_and_wait(argv, scripts.string());
  if (rc < 0) {
    fmt::print(stderr, "error: could not start {} -m {}: {}\n", kPython, module, std::strerror(errno));
    return 1;
  }
  return rc;
}

}  // namespace hopper
