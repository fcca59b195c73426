#!/bin/sh
# The committed study with whole avalanches (issue 23), without simulating (RECOUNT.md):
# 1. recount_avalanches.py --in-place rewrites every committed run's results.json with whole
#    sizes (size + transient_grains) and its statistics, and a "recounted" provenance key;
# 2. run_study.sh on a copy of those runs reuses every run (it makes only the small piles its
#    plan asks for) and regenerates each study's clogging_study.json/.md with the C++
#    (hopper clog-study), copies them here and redraws figures/ (the arch figures need the
#    clogs/*.csv snapshots, which are not committed: those PNGs are kept, sizes do not enter them);
# 3. a second --in-place adds the provenance to each clogging_study.json, and --check shows
#    the Python recount equals the C++ tables (the old-vs-whole table: $W/recount_table.md);
# 4. compare_engines.sh regenerates compare/.
# Idempotent: a recounted run is never recounted twice.
#   HOPPER=build/hopper data/clogging/recount_in_place.sh
set -e
cd "$(dirname "$0")/../.."
H=${HOPPER:-build/hopper}
W=${W:-out/recount_in_place}
py=/usr/bin/python3
$py data/clogging/recount_avalanches.py --in-place > /dev/null
rm -rf "$W"
for f in data/clogging/*/*/results.json; do
  d=$W/$(basename "$(dirname "$(dirname "$f")")")/$(basename "$(dirname "$f")")
  mkdir -p "$d" && cp "$f" "$d/"
done
O=$W HOPPER=$H JOBS=${JOBS:-2} sh data/clogging/run_study.sh
$py data/clogging/recount_avalanches.py --in-place --check > "$W/recount_table.md" && head -1 "$W/recount_table.md"
HOPPER=$H sh data/clogging/compare_engines.sh
