#include "input_checks.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/scene_reader.hpp"

namespace hopper {
namespace fs = std::filesystem;
namespace {

// "out/run/" names the folder "out/run".
fs::path folder_path(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

fs::path parent_or_here(const fs::path& p) {
  const fs::path up = p.parent_path();
  return up.empty() || up == p ? fs::path(".") : up;
}

}  // namespace

std::string unreadable_reason(const std::string& path, std::string_view noun) {
  std::error_code ec;
  const auto type = fs::status(path, ec).type();
  if (type == fs::file_type::not_found) return "no such file";
  if (type == fs::file_type::directory) return fmt::format("is a directory, not a {}", noun);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return fmt::format("cannot open: {}", std::strerror(errno));
  char byte;
  const bool failed = std::fread(&byte, 1, 1, f) == 0 && std::ferror(f);
  const int err = errno;
  std::fclose(f);
  return failed ? fmt::format("cannot read: {}", std::strerror(err)) : "";
}

std::string output_folder_problem(const std::string& path) {
  const fs::path p = folder_path(path);
  std::error_code ec;
  const auto type = fs::status(p, ec).type();
  if (type == fs::file_type::directory)
    return ::access(p.c_str(), W_OK | X_OK) == 0 ? "" : fmt::format("cannot write into it: {}", std::strerror(errno));
  if (type != fs::file_type::not_found) return "exists and is not a directory";
  // The nearest existing ancestor decides: it must be a folder we may create entries in.
  // (access() sees a read-only mount even for root; /proc and /sys are found on creation.)
  fs::path up = parent_or_here(p);
  while (fs::status(up, ec).type() == fs::file_type::not_found && up != parent_or_here(up)) up = parent_or_here(up);
  const auto up_type = fs::status(up, ec).type();
  if (up_type != fs::file_type::directory) return fmt::format("{} is not a directory", up.string());
  if (::access(up.c_str(), W_OK | X_OK) != 0)
    return fmt::format("cannot create: {}: {}", up.string(), std::strerror(errno));
  return "";
}

OutputFolder::OutputFolder(const std::string& path) {
  if (const auto why = output_folder_problem(path); !why.empty())
    throw SceneError(fmt::format("--out {}: {}", path, why));
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = folder_path(path); fs::status(p, ec).type() == fs::file_type::not_found; p = parent_or_here(p))
    missing.insert(missing.begin(), p);
  for (const auto& d : missing) {
    if (!fs::create_directory(d, ec) && ec) {
      const std::string why = ec.message();
      remove_created();  // undo the folders made so far
      throw SceneError(fmt::format("--out {}: cannot create: {}", path, why));
    }
    created_.push_back(d);
  }
}

OutputFolder::~OutputFolder() { remove_created(); }

void OutputFolder::remove_created() {
  std::error_code ec;
  for (auto d = created_.rbegin(); d != created_.rend(); ++d) fs::remove(*d, ec);  // only if still empty
  created_.clear();
}

}  // namespace hopper
