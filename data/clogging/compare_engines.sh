#!/bin/sh
# `hopper compare` of the two engines' clogging runs at every D/d both have, and of the
# protocol and fill checks against their reference point; run after run_study.sh (or
# recount_in_place.sh). Output: data/clogging/compare/*.txt, whole (KS test on the sizes,
# Welch on their mean, Poisson rates; settings and numbers derived from them listed, not
# judged), and a line per comparison with its verdict. Input: the committed results under
# data/clogging/ (O=out/clogging for a fresh run_study.sh). The committed runs keep
# results.json only: hopper compare notes the missing fields.bin and compares the rest.
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
O=${O:-data/clogging}
C=data/clogging/compare
T=data/tolerances/dem_vs_box2d.toml
mkdir -p $C
for xb in 0 0.5; do
  for d in $O/dem_xb$xb/dem_xb${xb}_r*/; do
    d=${d%/}; r=$(basename "$d"); b=$O/box2d_xb$xb/box2d${r#dem}
    [ -e "$d/results.json" ] && [ -e "$b/results.json" ] || continue
    $H compare "$d" "$b" --tolerances $T > $C/${r}_vs_box2d.txt 2>&1 || [ $? -le 1 ] || exit 2
  done
done
$H compare $O/dem_xb0/dem_xb0_r3.5 $O/protocol_kick/dem_xb0_r3.5 --tolerances $T \
    > $C/remove_arch_vs_kick_r3.5.txt 2>&1 || [ $? -le 1 ] || exit 2
$H compare $O/dem_xb0/dem_xb0_r3.5 $O/fill_100mm/dem_xb0_r3.5 --tolerances $T \
    > $C/fill_50_vs_100mm_r3.5.txt 2>&1 || [ $? -le 1 ] || exit 2
# Every comparison's verdict line (the whole table is in its file).
for f in $C/*.txt; do echo "$(basename "$f"): $(tail -1 "$f")"; done
