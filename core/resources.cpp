#include "core/resources.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <optional>

#include "core/input_error.hpp"
#include "version.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;

bool has_package(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "hopperplot", ec);
}

// The layout at ROOT, recognised by where its hopperplot package is.
std::optional<DataDir> layout_at(const fs::path& root, const std::string& origin) {
  if (has_package(root / "python")) return DataDir{root, root / "python", root / "tolerances", root / "scenes", origin};
  if (has_package(root / "scripts"))
    return DataDir{root, root / "scripts", root / "data" / "tolerances", root / "data" / "scenes", origin};
  return std::nullopt;
}

// BIN/../share/hopper of the running binary; empty when /proc is not there.
fs::path share_next_to_binary() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  return exe.parent_path().parent_path() / "share" / "hopper";
}

}  // namespace

DataDir data_dir() {
  if (const char* env = std::getenv("HOPPER_DATA_DIR"); env && *env) {
    if (auto d = layout_at(env, "HOPPER_DATA_DIR")) return *d;
    throw InputError(fmt::format("HOPPER_DATA_DIR={}: not a hopper data folder (wanted python/hopperplot, "
                                 "tolerances/ and scenes/, or a source tree's scripts/hopperplot)",
                                 env));
  }
  if (const fs::path share = share_next_to_binary(); !share.empty())
    if (auto d = layout_at(share, "installed")) return *d;
  if (auto d = layout_at(kSourceDir, "source tree")) return *d;
  const fs::path src = kSourceDir;
  return DataDir{src, src / "scripts", src / "data" / "tolerances", src / "data" / "scenes", "source tree (missing)"};
}

}  // namespace hopper
