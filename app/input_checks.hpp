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

// The lock file of an output folder (OUT/.hopper.lock): flock()ed by the command writing
// into OUT, with "pid P on host H since T: COMMAND" in it. The kernel drops the lock when
// the holder exits or is killed, so a killed run leaves nothing stale: the file stays,
// unlocked. Readers of run folders take results.json, snapshots/ etc. by name and never
// see it (a dot file, no digits: not a LAMMPS dump either).
inline constexpr const char* kLockFileName = ".hopper.lock";

// The output folder of a command, made once everything else has been checked, and held:
// one command per folder, so that two runs into one --out cannot overwrite each other's
// files. It throws SceneError (exit 2) for an --out that cannot be a folder or that
// another command holds (naming the holder), and on leaving removes the folders it
// created if they are still empty, so a command refused later (a pile of another scene,
// say) leaves nothing behind either.
class OutputFolder {
 public:
  explicit OutputFolder(const std::string& path);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

 private:
  void lock(const std::string& path);
  void remove_created();
  std::filesystem::path dir_;
  std::vector<std::filesystem::path> created_;  // outermost first
  int lock_fd_ = -1;
};

}  // namespace hopper
