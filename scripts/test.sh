#!/usr/bin/env bash
# Quick start 2: set up, build, run the whole test suite (what CI runs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh  # with -DHOPPER_WERROR=ON: a warning fails CI
cd build && ctest --output-on-failure -j "$(nproc)"
