#!/usr/bin/env bash
# Quick start 1: set up, build, run the default scene into out/default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/hopper run data/scenes/default.toml --out out/default "$@"
