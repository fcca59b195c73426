// Inputs and outputs of a command checked before any work, so that a refused command
// fails at once and writes nothing (README, "Exit codes": 2).
#pragma once
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hopper {

// Why `path` cannot be read as a `noun` ("no such file", "is a directory, not a pile
// file", "cannot open: Permission denied"), or "" when it can. Reads at most one byte.
std::string unreadable_reason(const std::string& path, std::string_view noun);

// Why `path` cannot become an output folder ("exists and is not a directory",
// "x is not a directory", "cannot create: x: Read-only file system"), or "". Writes nothing.
std::string output_folder_problem(const std::string& path);

// The output folder of a command, made once everything else has been checked. It throws
// SceneError (exit 2) for an --out that cannot be a folder, and on leaving removes the
// folders it created if they are still empty, so a command refused later (a pile of
// another scene, say) leaves nothing behind either.
class OutputFolder {
 public:
  explicit OutputFolder(const std::string& path);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

 private:
  void remove_created();
  std::vector<std::filesystem::path> created_;  // outermost first
};

}  // namespace hopper
