#include "input_checks.hpp"

#include <fcntl.h>
#include <fmt/chrono.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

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

// "pid P on host H since T: COMMAND", what a lock file holds and a refusal prints.
std::string holder_line() {
  char host[256] = "?";
  gethostname(host, sizeof host - 1);
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string cmd(std::istreambuf_iterator<char>(in), {});
  while (!cmd.empty() && cmd.back() == '\0') cmd.pop_back();
  std::replace(cmd.begin(), cmd.end(), '\0', ' ');
  const auto now = std::chrono::floor<std::chrono::seconds>(std::chrono::system_clock::now());
  return fmt::format("pid {} on host {} since {:%Y-%m-%dT%H:%M:%SZ}: {}\n", getpid(), host, now,
                     cmd.empty() ? "hopper" : cmd);
}

std::string read_all(int fd) {
  std::string s;
  char buf[4096];
  for (ssize_t n; (n = pread(fd, buf, sizeof buf, off_t(s.size()))) > 0;) s.append(buf, std::size_t(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
  return s;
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
  dir_ = folder_path(path);
  lock(path);
}

void OutputFolder::lock(const std::string& path) {
  const fs::path file = dir_ / kLockFileName;
  // O_CLOEXEC: a child (sweep runs, the Python tools) must not inherit the lock and keep
  // it after this process dies.
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    const std::string why = std::strerror(errno);
    remove_created();
    throw SceneError(fmt::format("--out {}: cannot create its lock file {}: {}", path, file.string(), why));
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = read_all(fd);
    ::close(fd);
    remove_created();
    if (err == EWOULDBLOCK)
      throw SceneError(fmt::format(
          "--out {}: in use by another hopper command ({}); two commands in one folder overwrite each other's "
          "files: wait for it to end or choose another --out",
          path, holder.empty() ? "it has not written its pid yet" : holder));
    throw SceneError(fmt::format("--out {}: cannot lock {}: {}", path, file.string(), std::strerror(err)));
  }
  const std::string me = holder_line();
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, me.data(), me.size(), 0) != ssize_t(me.size())) {
    // The lock holds without its note; a refused command then says it has no pid yet.
  }
  lock_fd_ = fd;
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  // A folder this command made and left empty goes, its lock file with it.
  if (!created_.empty() && fs::is_directory(dir_, ec)) {
    bool only_lock = true;
    for (const auto& e : fs::directory_iterator(dir_, ec)) only_lock = only_lock && e.path().filename() == kLockFileName;
    if (only_lock) fs::remove(dir_ / kLockFileName, ec);
  }
  remove_created();
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void OutputFolder::remove_created() {
  std::error_code ec;
  for (auto d = created_.rbegin(); d != created_.rend(); ++d) fs::remove(*d, ec);  // only if still empty
  created_.clear();
}

}  // namespace hopper
