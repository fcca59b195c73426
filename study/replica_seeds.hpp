// Replicas of a sweep point: N independent piles, one seed each, derived from the point's
// own seed (`scene.seed` after the sweep's [set], the command line's --set and the row's
// overrides), so that the same sweep file always makes the same piles:
//
//   replica 0:      the point's seed itself (a sweep of N = 1 is the sweep of before)
//   replica r >= 1: splitmix64(seed + r * 0x9E3779B97F4A7C15) >> 11
//
// splitmix64 (Steele, Lea, Flood 2014) is a bijection of 64-bit words with full
// avalanche, so nearby seeds (1, 2, 3 ...) give unrelated replica seeds; the shift keeps
// 53 bits, the range `scene.seed` accepts (an integer a double holds exactly). Every
// outlet of a point has the same replica seeds, so replica r of all outlets shares pile r,
// as the runs of one fill always have.
#pragma once
#include <cstdint>

namespace hopper {

inline constexpr int kMaxReplicas = 64;  // `replicas` and --replicas: in [1, kMaxReplicas]

std::uint64_t replica_seed(std::uint64_t point_seed, int replica);

}  // namespace hopper
