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
O=${O:-out/clogging}  # (recount_in_place.sh points it at a copy of the committed runs)
# Stop a point at a 95 % CI half-width of 20 % of the mean, 150 avalanches, or 30 simulated s.
STUDY="--avalanches 150 --cap-s 30 --set clog.target_rel_error=0.2 --jobs $J --quiet"
# D/d 2.5-5.5 in Box2D; the DEM (3-4x the cost per simulated second) to 5, where Box2D and
# the DEM already see one clog or none in 30 s.
for xb in 0 0.5; do
  $H clog-study $S --engines box2d --mixtures $xb --ratios 2.5 3 3.5 4 4.5 5 5.5 $STUDY --out $O/box2d_xb$xb
done
$H clog-study $S --engines dem --mixtures 0 --ratios 2.5 3 3.5 4 4.5 5 $STUDY --out $O/dem_xb0
# The unclogging protocol at one point: an upward kick instead of removing the arch.
$H clog-study $S --engines dem --mixtures 0 --ratios 3.5 $STUDY --set clog.unclog=kick --out $O/protocol_kick
# The fill height at one point: twice the study's fill (100 mm instead of 50 mm).
$H clog-study $S --engines dem --mixtures 0 --ratios 3.5 $STUDY --set fill.fill_height_mm=100 \
    --set hopper.height_mm=130 --out $O/fill_100mm
# The 20 % target where flow allows it: Box2D, monodisperse, up to 120 simulated s.
$H clog-study $S --engines box2d --mixtures 0 --ratios 2.5 3 3.5 --avalanches 150 --cap-s 120 \
    --set clog.target_rel_error=0.2 --jobs $J --quiet --out $O/box2d_xb0_long
# The DEM at X_B 0.5 where it clogs often enough to measure in 30 s (Box2D covers 4.5-5.5).
$H clog-study $S --engines dem --mixtures 0.5 --ratios 2.5 3 3.5 4 $STUDY --out $O/dem_xb0.5
for d in $O/*/; do
  n=$(basename "$d"); mkdir -p data/clogging/$n
  cp "$d"clogging_study.json "$d"clogging_study.md data/clogging/$n/
  for r in "$d"*/results.json; do
    [ -e "$r" ] && mkdir -p data/clogging/$n/$(basename "$(dirname "$r")") && cp "$r" data/clogging/$n/$(basename "$(dirname "$r")")/
  done
done
$H plot $O/box2d_xb0 $O/dem_xb0 $O/box2d_xb0.5 $O/dem_xb0.5 \
    --out data/clogging/figures
