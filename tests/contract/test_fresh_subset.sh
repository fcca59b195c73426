#!/usr/bin/env bash
# A committed study compared with a fresh run of a subset of it (issue 17): the rows are
# matched by name across the two folders (paths relative to each table), the rows of one
# side only are notes, and the verdict judges the shared row (exit 0 or 1, never 2 or 3).
# Usage: test_fresh_subset.sh HOPPER
set -uo pipefail
hopper=$(realpath "$1"); cd "$(dirname "$0")/../.."
source tests/harness.sh
# One point of data/clogging/dem_xb0 (D/d 3), 3 avalanches instead of 150: about 20 s.
"$hopper" clog-study data/clogging/scene.toml --engines dem --mixtures 0 --ratios 3 --avalanches 3 --cap-s 10 \
  --jobs 1 --quiet --out "$tmp/fresh" > "$tmp/study.log" 2>&1 || bad "clog-study: $(tail -3 "$tmp/study.log")"
"$hopper" compare data/clogging/dem_xb0 "$tmp/fresh" > "$tmp/cmp.log" 2>&1; rc=$?
[ "$rc" -le 1 ] && ok || bad "compare exited $rc: $(tail -3 "$tmp/cmp.log")"
grep -q "^dem_xb0_r3/clogging.avalanche_sizes" "$tmp/cmp.log" && ok || bad "the shared row dem_xb0_r3 was not compared"
grep -q "^differs: dem_xb0_r3: clog.avalanches: 150 vs 3" "$tmp/cmp.log" && ok || bad "the differing setting is not named"
grep -q "^note: row dem_xb0_r4: in A (data/clogging/dem_xb0) only" "$tmp/cmp.log" && ok || bad "rows of A only not noted"
# The same with the committed folder copied away (its runs travel with the table).
cp -r data/clogging/dem_xb0 "$tmp/committed_copy"
"$hopper" compare "$tmp/committed_copy" "$tmp/fresh" > "$tmp/cmp2.log" 2>&1; rc2=$?
[ "$rc2" = "$rc" ] && ok || bad "the copied study compares otherwise (exit $rc2 vs $rc)"
# (lines naming the folders differ: notes, their wrapped continuations, differs, the set in use)
diff <(grep -v "^note\|^  \|^differs\|^tolerances" "$tmp/cmp.log") <(grep -v "^note\|^  \|^differs\|^tolerances" "$tmp/cmp2.log") \
  > /dev/null && ok || bad "the copied study's table differs from the committed one's"
finish
