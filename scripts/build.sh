#!/usr/bin/env bash
# Configures and builds (Release) into build/. Usage: scripts/build.sh [extra cmake args]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHOPPER_WERROR=ON "$@" >/dev/null
cmake --build build -j "$(nproc)"
