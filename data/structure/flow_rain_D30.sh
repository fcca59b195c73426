#!/bin/sh
# Issue 19, point 4 with the rain piles: the three rain piles of the structure study
# (out/structure/rain_xb*/pile.bin, filled at dt 1 us by run_study.sh) opened at D = 30 mm with
# the settings of flow_frictionless_D30.toml (dt 2.7 us: --pile-any-fill accepts the pile's
# other time step; the grains, material and geometry are the pile's), psi_6 in flow. Resumable
# (a finished run is kept). Two runs at a time. The piles come from run_study.sh (PILES, default
# its out/structure; in a fresh clone run_study.sh pours all nine of its piles, about 2.5 core
# hours, the rain's 3 of them). fill.max_time_s is a limit the pours did not reach (the X_B 0.5
# pile was poured with 10, the others with 20; the runs record 20): it shapes no pile.
#   HOPPER=path/to/hopper data/structure/flow_rain_D30.sh
set -e
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
PILES=${PILES:-out/structure}
O=${O:-data/structure/flow_rain_D30}
SETS="--set time.dt_s=2.7e-6 --set run.transient_s=0.5 --set run.max_transient_s=1.5
  --set run.target_rel_error=0.02 --set run.min_duration_s=1.0 --set run.duration_s=3.0
  --set output.snapshot_interval_s=0 --set hopper.outlet_mm=30 --set measure.structure=true
  --set fill.rain_band_mm=20 --set fill.drop_height_mm=100 --set fill.pour_packing_fraction=0.2
  --set fill.max_time_s=20"
one() {
  d=$O/big_mass_fraction-$1
  [ -e "$d/results.json" ] && return 0
  if [ -e "$d/checkpoint.bin" ]; then r=--resume; else r=; fi
  $H run data/scenes/paper.toml --pile "$PILES/rain_xb$1/pile.bin" --pile-any-fill \
    --set grains.big_mass_fraction=$1 $SETS --threads 1 --quiet --no-snapshots $r --out "$d" >"$d.log" 2>&1
}
mkdir -p "$O"
one 0 & p=$!
one 0.5
wait $p
one 1
rm -f "$O"/*.log
