#!/usr/bin/env bash
# Quick start 1 (the main job): set up, build, run the default scene with the DEM engine and
# with the Box2D baseline, draw the DEM run's figures, and compare the two engines metric by
# metric (out/default_compare/REPORT.md). Extra arguments go to both runs (e.g. --set ...).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/hopper run data/scenes/default.toml --out out/default "$@"
./build/hopper run data/scenes/default.toml --engine box2d --out out/default_box2d "$@"
./build/hopper plot out/default --out out/default/figures
rc=0
./build/hopper compare out/default out/default_box2d --report out/default_compare || rc=$?
[ "$rc" -le 1 ] || exit "$rc"  # 1: a metric outside the DEM-vs-Box2D tolerances (listed above)
echo "report: out/default_compare/REPORT.md; figures: out/default/figures/"
