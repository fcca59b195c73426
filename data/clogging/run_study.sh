#!/bin/sh
# The command that produced data/clogging/ (issue 11). Resumable: run it again after an
# interruption; finished runs are reused, interrupted ones resume from their checkpoints.
# The runs go to out/clogging/ (checkpoints, clog snapshots); the tables, each run's
# results.json and the figures are copied into data/clogging/.
#   HOPPER=path/to/hopper JOBS=2 data/clogging/run_study.sh
set -e
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
J=${JOBS:-2}
S=data/clogging/scene.toml
O=out/clogging
# Stop a point at a 95 % CI half-width of 20 % of the mean, 150 avalanches, or 30 simulated s.
STUDY="--avalanches 150 --cap-s 30 --set clog.target_rel_error=0.2 --jobs $J --quiet"
R="--ratios 2.5 3 3.5 4 4.5 5 5.5"
for xb in 0 0.5; do
  for e in box2d dem; do
    $H clog-study $S --engines $e --mixtures $xb $R $STUDY --out $O/${e}_xb$xb
  done
done
# The unclogging protocol at one point: an upward kick instead of removing the arch.
$H clog-study $S --engines dem --mixtures 0 --ratios 3.5 $STUDY --set clog.unclog=kick --out $O/protocol_kick
# The fill height at one point: twice the study's fill (100 mm instead of 50 mm).
$H clog-study $S --engines dem --mixtures 0 --ratios 3.5 $STUDY --set fill.fill_height_mm=100 \
    --set hopper.height_mm=130 --out $O/fill_100mm
for d in $O/*/; do
  n=$(basename "$d"); mkdir -p data/clogging/$n
  cp "$d"clogging_study.json "$d"clogging_study.md data/clogging/$n/
  for r in "$d"*/results.json; do
    [ -e "$r" ] && mkdir -p data/clogging/$n/$(basename "$(dirname "$r")") && cp "$r" data/clogging/$n/$(basename "$(dirname "$r")")/
  done
done
PYTHONPATH=scripts python3 -m hopperplot.clog_figures $O/box2d_xb0 $O/dem_xb0 $O/box2d_xb0.5 $O/dem_xb0.5 \
    --out data/clogging/figures
