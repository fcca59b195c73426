// The pair pass over a range of pair slots, on the widest SIMD target this CPU has
// (Google Highway's runtime dispatch: AVX-512, AVX2, SSE4, SSSE3 or Highway's portable
// 128-bit emulation), or on the scalar reference (pair_force.hpp).
//
// How the lanes stay full: a block of candidate pairs is tested for contact in SIMD
// (positions and radii gathered by grain index); pairs apart are zeroed in place, and the
// touching ones are compacted (slot, grains, dx, dy, d^2, radii) into small lane-aligned
// buffers, over which the contact law runs with every lane busy. Each pair writes only its
// own slot, so the result does not depend on the thread count, the range split or the lane
// width; with no fused multiply-add (pair_force.hpp) it has the same bits on every target.
//
// HOPPER_SIMD=auto|scalar|ssse3|sse4|avx2|avx512|emu128 in the environment (read when the
// first DemEngine is made) forces a target: tests compare them, benchmarks time them.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "pair_force.hpp"

namespace hopper {

// Pairs [k0, k1) of `p`; friction chooses the law's tangential part (as DemEngine's).
void pair_pass(const PairArrays& p, const PairMaterial& mat, double dt, bool friction, std::size_t k0,
               std::size_t k1);

// The target pair_pass runs on now: "avx512", "avx2", "sse4", "ssse3", "emu128" or "scalar".
std::string simd_target();
// The targets this binary has and this CPU runs, best first, "scalar" last.
std::vector<std::string> simd_targets_available();
// Forces a target ("auto": the best available). Throws std::invalid_argument for a name not
// in simd_targets_available() (or "auto"). Not thread-safe: call between passes.
void select_simd_target(std::string_view name);
// Applies HOPPER_SIMD once per process (DemEngine's constructor calls it); throws as above.
void select_simd_target_from_env();

}  // namespace hopper
