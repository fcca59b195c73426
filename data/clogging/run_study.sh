#!/bin/sh
# The command that produced data/clogging/ (one process at a time; resumable: run it again
# after an interruption and finished runs are reused, interrupted ones resume).
set -e
cd "$(dirname "$0")/../.."
build/hopper clog-study data/clogging/scene.toml --engines box2d --mixtures 0 0.5 --ratios 2.5 3 3.5 4 5 \
    --avalanches 12 --cap-s 15 --out data/clogging/box2d --quiet
build/hopper clog-study data/clogging/scene.toml --engines dem --mixtures 0 --ratios 2.5 3 3.5 4 \
    --avalanches 8 --cap-s 6 --out data/clogging/dem --quiet
PYTHONPATH=scripts python3 -m hopperplot.clog_figures data/clogging/box2d data/clogging/dem --out data/clogging/figures
