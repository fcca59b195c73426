// SHA-256 (FIPS 180-4) of a string, as lower-case hex: the scene hash in results.
#pragma once
#include <string>
#include <string_view>

namespace hopper {
std::string sha256_hex(std::string_view data);
}
