#!/bin/sh
# compare_engines.sh on the recounted study (whole avalanches, issue 23): `hopper compare` of
# DEM and Box2D at every D/d both have, and of the protocol and fill checks, on the results
# that recount_avalanches.py --write out/recount wrote. Output: out/recount/compare/*.txt;
# prints the avalanche lines (KS on the sizes, Welch on the means, Poisson clog rates) next to
# those of the committed data/clogging/compare/ (the old sizes).
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
O=out/recount
C=$O/compare
mkdir -p $C
cmp() {  # cmp A B NAME
  $H compare "$1" "$2" --tolerances data/tolerances/dem_vs_box2d.toml > $C/$3.txt 2>&1
  for f in data/clogging/compare/$3.txt $C/$3.txt; do
    grep -H -E "avalanche_sizes |avalanche_sizes.mean|arch_rate" $f | sed 's/  */ /g'
  done
}
for xb in 0 0.5; do
  for d in $O/dem_xb$xb/dem_xb${xb}_r*/; do
    r=$(basename "$d"); b=$O/box2d_xb$xb/box2d${r#dem}
    [ -e "$d/results.json" ] && [ -e "$b/results.json" ] || continue
    cmp "$d" "$b" ${r}_vs_box2d
  done
done
cmp $O/dem_xb0/dem_xb0_r3.5 $O/protocol_kick/dem_xb0_r3.5 remove_arch_vs_kick_r3.5
cmp $O/dem_xb0/dem_xb0_r3.5 $O/fill_100mm/dem_xb0_r3.5 fill_50_vs_100mm_r3.5
