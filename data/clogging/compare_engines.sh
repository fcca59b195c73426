#!/bin/sh
# `hopper compare` of the two engines' clogging runs at every D/d both have, and of the
# protocol and fill checks against their reference point; run after run_study.sh.
# Output: data/clogging/compare/*.txt, whole (KS test on the sizes, Welch on their mean,
# Poisson rates; settings and numbers derived from them listed, not judged), and a line
# per comparison with its verdict. Input: the committed results under data/clogging/
# (O=out/clogging for a fresh run_study.sh).
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
O=${O:-data/clogging}
C=data/clogging/compare
mkdir -p $C
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
# The committed results keep results.json only (fields.bin is not committed): without
# its sidecar a run is compared without its field maps (the fields measurement dropped).
run() {  # run DIR: DIR itself, or a copy of its results.json without the fields measurement
  if [ -e "$1/fields.bin" ] || ! grep -q '"fields"' "$1/results.json"; then echo "$1"; return; fi
  dst=$T/$(echo "$1" | tr / _); mkdir -p "$dst"
  /usr/bin/python3 -c 'import json, sys
r = json.load(open(sys.argv[1])); r["measurements"].pop("fields", None); json.dump(r, open(sys.argv[2], "w"))' \
    "$1/results.json" "$dst/results.json"
  echo "$dst"
}
for xb in 0 0.5; do
  for d in $O/dem_xb$xb/dem_xb${xb}_r*/; do
    r=$(basename "$d"); b=$O/box2d_xb$xb/box2d${r#dem}
    [ -e "$d/results.json" ] && [ -e "$b/results.json" ] || continue
    $H compare "$(run "$d")" "$(run "$b")" --tolerances data/tolerances/dem_vs_box2d.toml > $C/${r}_vs_box2d.txt 2>&1 || [ $? -le 1 ] || exit 2
  done
done
$H compare "$(run $O/dem_xb0/dem_xb0_r3.5)" "$(run $O/protocol_kick/dem_xb0_r3.5)" --tolerances data/tolerances/dem_vs_box2d.toml \
    > $C/remove_arch_vs_kick_r3.5.txt 2>&1 || [ $? -le 1 ] || exit 2
$H compare "$(run $O/dem_xb0/dem_xb0_r3.5)" "$(run $O/fill_100mm/dem_xb0_r3.5)" --tolerances data/tolerances/dem_vs_box2d.toml \
    > $C/fill_50_vs_100mm_r3.5.txt 2>&1 || [ $? -le 1 ] || exit 2
# Every comparison's verdict line (the whole table is in its file).
for f in $C/*.txt; do echo "$(basename "$f"): $(tail -1 "$f")"; done
