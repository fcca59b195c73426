#!/usr/bin/env bash
# The sanitizer job (CI, after scripts/test.sh): ASan + UBSan build in build-asan, then the
# unit tests, the analytic tests and both CLI scripts, where any finding fails the job:
# ASan halts on the first error, UBSan is built with -fno-sanitize-recover=all (every
# report aborts), LSan reports leaks at exit.
# Not run here (time): the regression tests (full hopper runs, minutes even without
# sanitizers), the Box2D tests (long discharges; Box2D itself is a system library without
# instrumentation) and the allocation test (it replaces operator new, which ASan owns).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
start=$(date +%s)

# No -DHOPPER_WERROR=ON here: GCC's warnings change with -fsanitize (its instrumentation feeds
# -Wmaybe-uninitialized and -Wstringop-* false positives), and this build has not been checked
# warning-free; scripts/build.sh (scripts/test.sh) is the warning gate.
cmake -S . -B build-asan -G Ninja -DHOPPER_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="-fno-sanitize-recover=all" >/dev/null
cmake --build build-asan -j "$jobs" --target test_unit test_analytic hopper

# libgomp keeps its thread pool (and per-thread data) alive until exit by design; LSan
# would call those leaks. Only those frames are suppressed; a leak in our code still fails.
cat > build-asan/lsan.supp <<'SUPP'
leak:libgomp.so
SUPP
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$PWD/build-asan/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export OMP_WAIT_POLICY=PASSIVE

build-asan/tests/test_unit --gtest_brief=1
build-asan/tests/test_analytic --gtest_brief=1
bash tests/cli/test_cli.sh build-asan/hopper
bash tests/cli/test_corrupt_files.sh build-asan/hopper
echo "test_sanitize: all clean in $(( $(date +%s) - start )) s"
