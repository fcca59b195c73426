#include "study/replica_seeds.hpp"

namespace hopper {

std::uint64_t replica_seed(std::uint64_t point_seed, int replica) {
  if (replica == 0) return point_seed;
  std::uint64_t z = point_seed + std::uint64_t(replica) * 0x9E3779B97F4A7C15ull;  // wraps: defined for unsigned
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return (z ^ (z >> 31)) >> 11;
}

}  // namespace hopper
