#!/usr/bin/env bash
# `hopper sweep` as a user meets it: a tiny sweep of 3 runs in parallel sharing one pile,
# its resume after a kill, the emitted GNU parallel and Slurm files run for real (GNU
# parallel) and by a stand-in sbatch that runs each array task in turn, and bad sweep files.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
root=$(pwd)
source tests/harness.sh
py=/usr/bin/python3
rows_ok() {  # rows_ok TABLE N: N rows, all ok, with a flow rate
  $py -c "
import json, sys, math
t = json.load(open(sys.argv[1])); n = int(sys.argv[2])
assert len(t) == n, len(t)
for r in t: assert r['ok'] and r['flow_mS_per_s'] is not None and r['flow_mS_per_s'] > 0, r
" "$1" "$2"
}
# The committed tiny sweep, its scene made absolute so that copies elsewhere still find it.
sed "s|^scene = .*|scene = \"$root/tests/scenes/small_hopper.toml\"|" tests/sweep/tiny.toml > "$tmp/tiny.toml"

# 1. Three runs at once, one pile for all (the outlet does not change the fill).
"$hopper" sweep "$tmp/tiny.toml" --out "$tmp/s1" --quiet > "$tmp/s1.log" 2>&1 && ok || { bad "sweep failed"; tail -5 "$tmp/s1.log"; }
rows_ok "$tmp/s1/table.json" 3 && ok || bad "table of the local sweep"
[ "$(ls -d "$tmp"/s1/piles/*/ | wc -l)" = 1 ] && ok || bad "not one shared pile: $(ls "$tmp/s1/piles")"
for d in outlet_mm-12 outlet_mm-14 outlet_mm-16; do
  [ -s "$tmp/s1/$d/results.json" ] && grep -q -- "--pile" "$tmp/s1/$d/log.txt" 2>/dev/null || grep -q '"pile_from": ".*pile.bin"' "$tmp/s1/$d/results.json" || bad "$d did not start from the shared pile"
done
ok
# Run again: every run is reused, nothing recomputed.
before=$(stat -c %Y "$tmp/s1/outlet_mm-12/results.json")
sleep 1
"$hopper" sweep "$tmp/tiny.toml" --out "$tmp/s1" --quiet > /dev/null 2>&1 && ok || bad "rerun failed"
[ "$(stat -c %Y "$tmp/s1/outlet_mm-12/results.json")" = "$before" ] && ok || bad "a finished run was rerun"

# 2. Killed in the middle, resumed: the same table as the uninterrupted sweep.
sed -e 's/"run.duration_s" = 0.06/"run.duration_s" = 0.3/' -e 's/\[set\]/[set]\n"output.checkpoint_interval_s" = 0.01/' "$tmp/tiny.toml" > "$tmp/long.toml"
setsid "$hopper" sweep "$tmp/long.toml" --out "$tmp/s2" --quiet > "$tmp/s2.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do  # until a run has written a checkpoint
  ls "$tmp"/s2/*/checkpoint.bin > /dev/null 2>&1 && break
  sleep 0.1
done
kill -INT -- -"$pid" 2>/dev/null
wait "$pid"
rc=$?
[ "$rc" = 130 ] && ok || bad "killed sweep exited $rc, not 130"
ls "$tmp"/s2/*/checkpoint.bin > /dev/null 2>&1 && ok || bad "no checkpoint left by the killed sweep"
"$hopper" sweep "$tmp/long.toml" --out "$tmp/s2" --quiet > "$tmp/s2b.log" 2>&1 && ok || { bad "resumed sweep failed"; tail -5 "$tmp/s2b.log"; }
rows_ok "$tmp/s2/table.json" 3 && ok || bad "table of the resumed sweep"
grep -q -- "--resume" "$tmp"/s2/*/log.txt 2>/dev/null || grep -l "checkpoint" "$tmp"/s2/*/log.txt > /dev/null 2>&1
"$hopper" sweep "$tmp/long.toml" --out "$tmp/s3" --quiet > /dev/null 2>&1 && ok || bad "uninterrupted long sweep failed"
$py -c "
import json, sys
a = {r['name']: r['flow_mS_per_s'] for r in json.load(open(sys.argv[1]))}
b = {r['name']: r['flow_mS_per_s'] for r in json.load(open(sys.argv[2]))}
assert a == b, (a, b)
" "$tmp/s2/table.json" "$tmp/s3/table.json" && ok || bad "resumed sweep differs from the uninterrupted one"

# 3. GNU parallel: the emitted job lists, run for real, then the merge.
if command -v parallel > /dev/null; then
  "$hopper" sweep "$tmp/tiny.toml" --out "$tmp/p" --emit parallel > "$tmp/p.log" 2>&1 && ok || bad "--emit parallel"
  [ "$(wc -l < "$tmp/p/runs.jobs")" = 3 ] && [ "$(wc -l < "$tmp/p/piles.jobs")" = 1 ] && ok || bad "job lists"
  JOBS=2 bash "$tmp/p/run_parallel.sh" > "$tmp/p_run.log" 2>&1 && ok || { bad "run_parallel.sh"; tail -5 "$tmp/p_run.log"; }
  rows_ok "$tmp/p/table.json" 3 && ok || bad "table after GNU parallel"
else
  echo "note: GNU parallel not installed (scripts/setup.sh installs it): --emit parallel not run"
fi

# 4. Slurm: a stand-in sbatch that runs every array task of a script in turn.
mkdir -p "$tmp/bin"
cat > "$tmp/bin/sbatch" <<'SB'
#!/usr/bin/env bash
# Stand-in for Slurm's sbatch: honours --parsable and --dependency (by running in order),
# runs the script once per index of its "#SBATCH --array=1-N" line, and prints a job id.
parsable=0; script=""
for a in "$@"; do case "$a" in --parsable) parsable=1 ;; --dependency=*|--kill-on-invalid-dep=*) ;; *) script="$a" ;; esac; done
n=$(sed -n 's/^#SBATCH --array=1-\([0-9]*\).*/\1/p' "$script")
id=$((RANDOM + 1000))
if [ -n "$n" ]; then
  for i in $(seq 1 "$n"); do SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_JOB_ID=$id bash "$script" || echo "task $i failed" >&2; done
else
  bash "$script"
fi
[ "$parsable" = 1 ] && echo "$id" || echo "Submitted batch job $id"
SB
chmod +x "$tmp/bin/sbatch"
"$hopper" sweep "$tmp/tiny.toml" --out "$tmp/sl" --emit slurm > "$tmp/sl.log" 2>&1 && ok || bad "--emit slurm"
grep -q "^#SBATCH --array=1-3" "$tmp/sl/runs.sbatch" && grep -q -- "--kill-on-invalid-dep=yes --dependency=afterok" "$tmp/sl/submit.sh" && ok || bad "sbatch files"
PATH="$tmp/bin:$PATH" bash "$tmp/sl/submit.sh" > "$tmp/sl_run.log" 2>&1 && ok || { bad "submit.sh"; tail -5 "$tmp/sl_run.log"; }
rows_ok "$tmp/sl/table.json" 3 && ok || bad "table after the Slurm stand-in"

# 5. Bad sweep files: exit 2, the file and the key named, nothing written.
expect2() {  # expect2 PATTERN FILE_CONTENT
  printf '%s\n' "$2" > "$tmp/bad.toml"
  out=$("$hopper" sweep "$tmp/bad.toml" --out "$tmp/badout" 2>&1); rc=$?
  [ "$rc" = 2 ] && echo "$out" | grep -qF -- "$1" && [ ! -e "$tmp/badout" ] && ok || bad "bad sweep ($1): rc $rc: $out"
}
expect2 "scene: missing" '[axes]
"hopper.outlet_mm" = [10]'
expect2 "nope: unknown key" "scene = \"$root/tests/scenes/small_hopper.toml\"
nope = 1"
expect2 "hopper.outlet_mmm: unknown key" "scene = \"$root/tests/scenes/small_hopper.toml\"
[axes]
\"hopper.outlet_mmm\" = [10]" 
expect2 "must be a non-empty array" "scene = \"$root/tests/scenes/small_hopper.toml\"
[axes]
\"hopper.outlet_mm\" = 10"
expect2 "engines: each must be" "scene = \"$root/tests/scenes/small_hopper.toml\"
engines = [\"bullet\"]
[axes]
\"hopper.outlet_mm\" = [10]"
expect2 "the sweep has no runs" "scene = \"$root/tests/scenes/small_hopper.toml\""
expect2 "outlet_mm" "scene = \"$root/tests/scenes/small_hopper.toml\"
[axes]
\"hopper.outlet_mm\" = [12, 500]"
finish
