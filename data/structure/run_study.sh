#!/bin/sh
# The pile-structure study (issue 19): the paper's hopper at its full fill
# (data/scenes/paper.toml), X_B = 0, 0.5 and 1, one pile per fill protocol, with the
# structure observer (psi_6, crystalline fraction, Z; docs/physics.md §6.10). Resumable:
# a pile whose fill.json exists is kept. Piles go to out/structure/; each fill.json is
# copied into data/structure/<name>/, then summarize.py writes data/structure/table.md.
#   HOPPER=path/to/hopper data/structure/run_study.sh   (two piles at a time: 2 cores)
set -e
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
O=${O:-out/structure}
mkdir -p "$O"
# name | overrides
cat >"$O.list" <<LIST
batches_xb0|grains.big_mass_fraction=0
batches_xb0.5|grains.big_mass_fraction=0.5
frictionless_xb0|grains.big_mass_fraction=0 fill.friction=0
frictionless_xb0.5|grains.big_mass_fraction=0.5 fill.friction=0
batches_xb1|grains.big_mass_fraction=1
frictionless_xb1|grains.big_mass_fraction=1 fill.friction=0
rain_xb0|grains.big_mass_fraction=0 fill.rain_band_mm=20 fill.drop_height_mm=100 fill.pour_packing_fraction=0.2 fill.max_time_s=20
rain_xb0.5|grains.big_mass_fraction=0.5 fill.rain_band_mm=20 fill.drop_height_mm=100 fill.pour_packing_fraction=0.2 fill.max_time_s=20
rain_xb1|grains.big_mass_fraction=1 fill.rain_band_mm=20 fill.drop_height_mm=100 fill.pour_packing_fraction=0.2 fill.max_time_s=20
LIST
one() {
  name=${1%%|*}; sets=""
  for kv in ${1#*|}; do sets="$sets --set $kv"; done
  [ -e "$O/$name/fill.json" ] || $H fill data/scenes/paper.toml $sets --set measure.structure=true --quiet --out "$O/$name" \
    >"$O/$name.log" 2>&1 || { echo "failed: $name (see $O/$name.log)"; return 1; }
  mkdir -p "data/structure/$name" && cp "$O/$name/fill.json" "data/structure/$name/"
}
mkdir -p "$O"
# One pile per core at a time, in list order (POSIX sh: a pair at a time; an odd last one alone).
while read -r a; do
  if read -r b; then
    one "$a" & pa=$!; one "$b" || true; wait $pa || true
  else
    one "$a" || true
  fi
done <"$O.list"
/usr/bin/python3 data/structure/summarize.py data/structure >data/structure/table.md
cat data/structure/table.md
