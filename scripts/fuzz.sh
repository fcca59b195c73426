#!/usr/bin/env bash
# Fuzzes the scene reader and the DEM state loader with libFuzzer (clang, ASan + UBSan):
#   bash scripts/fuzz.sh [seconds per target, default 600]
# The targets run one after the other, one process each (the machine is shared). New
# inputs go to build-fuzz/work_*; the committed seeds and fixed-crash regression inputs in
# tests/fuzz/corpus_* are only read. A finding stops its target with the input written
# to build-fuzz/crash-*; fix it, then commit the input to tests/fuzz/corpus_* as a regression.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-600}

# clang, its libFuzzer/sanitizer runtime and its OpenMP (Debian 12), only if missing.
bash scripts/setup.sh clang libclang-rt-14-dev libomp-14-dev

CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHOPPER_FUZZ=ON >/dev/null
cmake --build build-fuzz -j "${JOBS:-1}" --target fuzz_scene fuzz_state

bin=build-fuzz/tests/fuzz
mkdir -p build-fuzz/work_scene build-fuzz/work_state
"$bin/fuzz_state" -write_seeds=build-fuzz/work_state  # valid states of this build's format
# Leak checks on (a leak is a finding); allocations are capped far above what a valid
# input of -max_len bytes needs, so "allocates without bound" is a finding too.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
common=(-max_total_time="$secs" -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1)
echo "fuzz: fuzz_scene for $secs s"
"$bin/fuzz_scene" "${common[@]}" -max_len=4096 -dict=tests/fuzz/scene.dict -artifact_prefix=build-fuzz/crash-scene- \
  build-fuzz/work_scene tests/fuzz/corpus_scene
echo "fuzz: fuzz_state for $secs s"
"$bin/fuzz_state" "${common[@]}" -max_len=16384 -artifact_prefix=build-fuzz/crash-state- \
  build-fuzz/work_state tests/fuzz/corpus_state
