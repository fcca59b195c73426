#!/bin/sh
# The reduced validation campaign (issue 9) and everything committed from it in
# data/validation/. Resumable: run it again after an interruption (finished runs are
# reused, interrupted ones resume from their checkpoints).
#   HOPPER=path/to/hopper data/validation/run_campaign.sh     (default build/hopper)
# The full-scale study for a cluster: README.md, "The validation campaign".
set -e
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
V=data/validation
O=out/validation
# 5 mixtures x 6 outlets, 2 at a time, one pile per mixture; table.{json,csv,md}, beverloo.json.
$H sweep $V/campaign.toml --out $O --quiet
# The committed part: the merged table, the fits, every run's results.json.
cp $O/table.json $O/table.csv $O/table.md $O/beverloo.json $V/
for r in $O/*/results.json; do
  n=$(basename "$(dirname "$r")"); mkdir -p $V/runs/$n; cp "$r" $V/runs/$n/
done
# The sweep figures (Q vs D with the fits, Q vs X_B, key area v_n and phi vs X_B, H_c vs X_B).
$H plot $O/*/results.json --out $V/figures
# Every reduction at once, measured at one point (X_B 0.5, D 30 mm) against the full
# setting: the paper's fill (425 mm) at the same dt (data/runs/paper_D30, 2 s measured),
# and the paper's fill, dt = 1 us and 5 s windows (results_v1_dt1us_5s.json).
$H compare data/runs/paper_D30 $O/big_mass_fraction-0.5_outlet_mm-30 --tolerances data/tolerances/timestep.toml \
    --report $V/reduction_vs_full > $V/reduction_vs_full.txt || true
$H compare data/runs/paper_D30/results_v1_dt1us_5s.json $O/big_mass_fraction-0.5_outlet_mm-30 \
    --tolerances data/tolerances/timestep.toml > $V/reduction_vs_paper_dt.txt || true
# The fill reduction at a second outlet: the full pile at D = 20 mm (X_B 0.5), poured anew.
[ -e $V/full_fill_D20/results.json ] || $H run data/scenes/paper.toml --set time.dt_s=2.7e-6 --set run.transient_s=0.5 \
    --set run.max_transient_s=1.5 --set run.target_rel_error=0.02 --set run.min_duration_s=1.0 --set run.duration_s=3 \
    --set output.snapshot_interval_s=0 --set hopper.outlet_mm=20 --out out/full_fill_D20 --quiet --no-snapshots &&
    mkdir -p $V/full_fill_D20 && cp out/full_fill_D20/results.json out/full_fill_D20/fields.bin $V/full_fill_D20/
$H compare $V/full_fill_D20 $O/big_mass_fraction-0.5_outlet_mm-20 --tolerances data/tolerances/timestep.toml \
    > $V/reduction_vs_full_D20.txt || true
/usr/bin/python3 $V/summarize.py $O > $V/summary.md
# H_c against X_B at the full fill (the reduced pile has no mass-flow region): 4 new piles and
# runs at D = 30 mm, with data/runs/paper_D30 for X_B 0.5.
$H sweep $V/hc_full.toml --out out/hc_full --quiet
for r in out/hc_full/*/results.json; do
  n=$(basename "$(dirname "$r")"); mkdir -p $V/hc_full/$n; cp "$r" $V/hc_full/$n/
done
cp out/hc_full/table.json out/hc_full/table.md $V/hc_full/
$H plot out/hc_full/*/results.json data/runs/paper_D30 --only sweep_Hc_vs_XB --out $V/figures
