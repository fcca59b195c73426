// Files appear whole or not at all: written to a temporary beside the target, flushed,
// then renamed over it (rename is atomic on POSIX file systems).
#pragma once
#include <functional>
#include <ostream>
#include <string>

namespace hopper {

void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write, bool binary = false);
void write_atomic_text(const std::string& path, const std::string& text);

}  // namespace hopper
