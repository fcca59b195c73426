#!/bin/sh
# `hopper compare` of the two engines' clogging runs at every D/d both have, and of the
# protocol and fill checks against their reference point; run after run_study.sh.
# Output: data/clogging/compare/*.txt (KS test on the sizes, Welch on the means, Poisson rates).
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
O=out/clogging
C=data/clogging/compare
mkdir -p $C
for xb in 0 0.5; do
  for d in $O/dem_xb$xb/dem_xb${xb}_r*/; do
    r=$(basename "$d"); b=$O/box2d_xb$xb/box2d${r#dem}
    [ -e "$d/results.json" ] && [ -e "$b/results.json" ] || continue
    $H compare "$d" "$b" --tolerances data/tolerances/dem_vs_box2d.toml > $C/${r}_vs_box2d.txt 2>&1
  done
done
$H compare $O/dem_xb0/dem_xb0_r3.5 $O/protocol_kick/dem_xb0_r3.5 --tolerances data/tolerances/dem_vs_box2d.toml \
    > $C/remove_arch_vs_kick_r3.5.txt 2>&1
$H compare $O/dem_xb0/dem_xb0_r3.5 $O/fill_100mm/dem_xb0_r3.5 --tolerances data/tolerances/dem_vs_box2d.toml \
    > $C/fill_50_vs_100mm_r3.5.txt 2>&1
# The one-line verdicts of the statistical tests, for REPORT.md.
grep -H -E "avalanche_sizes |avalanche_sizes.mean|arch_rate" $C/*.txt | sed 's/  */ /g'
