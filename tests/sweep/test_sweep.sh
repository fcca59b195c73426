#!/usr/bin/env bash
# `hopper sweep` as a user meets it: a tiny sweep of 3 runs in parallel sharing one pile, one of
# 2 outlets x 2 replica piles,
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
# The same sweep one run at a time: the schedule differs, the results do not (every bit but
# timing and paths); the progress names the order.
"$hopper" sweep "$tmp/tiny.toml" --out "$tmp/s1j1" --jobs 1 > "$tmp/s1j1.log" 2>&1 && ok || { bad "--jobs 1 sweep failed"; tail -5 "$tmp/s1j1.log"; }
grep -q "^sweep order: piles first, then runs longest first by estimated cost" "$tmp/s1j1.log" && ok || bad "no order line: $(head -3 "$tmp/s1j1.log")"
for d in outlet_mm-12 outlet_mm-14 outlet_mm-16; do
  $py tests/sweep/same_results.py "$tmp/s1/$d/results.json" "$tmp/s1j1/$d/results.json" || bad "--jobs 1 and --jobs 3 differ: $d"
done
ok
# Rows of unequal cost: the emitted job list (the local order too) is longest first.
sed -e '/^"run.duration_s" = /d' -e 's/^"hopper.outlet_mm" = .*/"run.duration_s" = [0.03, 0.09, 0.06]/' "$tmp/tiny.toml" > "$tmp/uneven.toml"
"$hopper" sweep "$tmp/uneven.toml" --out "$tmp/u" --emit parallel > /dev/null 2>&1 && ok || bad "--emit parallel uneven"
[ "$(grep -o "duration_s-0\.0[0-9]" "$tmp/u/runs.jobs" | uniq | tr '\n' ' ')" = "duration_s-0.09 duration_s-0.06 duration_s-0.03 " ] &&
  ok || bad "runs.jobs not longest first: $(cat "$tmp/u/runs.jobs")"
# Run again: every run is reused, nothing recomputed.
before=$(stat -c %Y "$tmp/s1/outlet_mm-12/results.json")
sleep 1
"$hopper" sweep "$tmp/tiny.toml" --out "$tmp/s1" --quiet > /dev/null 2>&1 && ok || bad "rerun failed"
[ "$(stat -c %Y "$tmp/s1/outlet_mm-12/results.json")" = "$before" ] && ok || bad "a finished run was rerun"
# Its piles deleted (to save disk), a finished sweep makes none again: a pile is for runs to do.
rm -rf "$tmp/s1/piles"
"$hopper" sweep "$tmp/tiny.toml" --out "$tmp/s1" --quiet > /dev/null 2>&1 && ok || bad "rerun without piles failed"
[ ! -e "$tmp/s1/piles" ] || [ -z "$(ls -A "$tmp/s1/piles")" ] && ok || bad "a pile was made for finished runs: $(ls "$tmp/s1/piles")"
[ "$(stat -c %Y "$tmp/s1/outlet_mm-12/results.json")" = "$before" ] && ok || bad "a finished run was rerun without its pile"

# 1b. Replicas (--replicas over the file's): two outlets x two piles, replica r of both outlets
# on pile r; each point's pooled Q on both of its rows; the merge again gives the same bytes.
sed 's/= \[12, 14, 16\]/= [12, 14]/' "$tmp/tiny.toml" | sed '1i replicas = 3' > "$tmp/rep.toml"
"$hopper" sweep "$tmp/rep.toml" --replicas 2 --out "$tmp/rep" --quiet > "$tmp/rep.log" 2>&1 && ok || { bad "replica sweep failed"; tail -5 "$tmp/rep.log"; }
[ "$(ls -d "$tmp"/rep/piles/*/ | wc -l)" = 2 ] && ok || bad "not one pile per replica: $(ls "$tmp/rep/piles")"
$py -c "
import json, sys, math
t = json.load(open(sys.argv[1]))
assert [r['name'] for r in t] == ['outlet_mm-12_r0', 'outlet_mm-12_r1', 'outlet_mm-14_r0', 'outlet_mm-14_r1'], t
assert [r['replica'] for r in t] == [0, 1, 0, 1] and t[0]['point'] == t[1]['point'] == 'outlet_mm-12'
assert t[0]['seed'] == t[2]['seed'] != t[1]['seed'] == t[3]['seed'], [r['seed'] for r in t]  # pile r shared by the outlets
for a, b in ((t[0], t[1]), (t[2], t[3])):
    assert a['point_flow'] == b['point_flow'], (a['point_flow'], b['point_flow'])
    p = a['point_flow']
    used = [r for r in (a, b) if r['ok'] and r['steady'] and not r['clogged']]
    assert p['replicas'] == len(used), (p, used)
    if p['replicas'] == 2:
        q = [r['flow_mS_per_s'] for r in used]
        se = abs(q[0] - q[1]) / 2  # s / sqrt(2) for two values
        assert math.isclose(p['mean'], sum(q) / 2, rel_tol=1e-12) and math.isclose(p['se_between'], se, rel_tol=1e-9), p
        assert p['error_used'] in ('between_replicas', 'block_floor') and p['ndf'] == 1, p
    elif p['replicas'] == 1:
        assert p['error_used'] == 'block_one_pile', p
" "$tmp/rep/table.json" && ok || bad "replica table"
grep -q "^| point | engine |" "$tmp/rep/table.md" && ok || bad "table.md has no table of points"
cp "$tmp/rep/table.json" "$tmp/rep_table.json"
"$hopper" sweep "$tmp/rep.toml" --replicas 2 --out "$tmp/rep" --merge --quiet > /dev/null 2>&1 && cmp -s "$tmp/rep/table.json" "$tmp/rep_table.json" && ok || bad "the merge of the same runs differs"
# Compared with itself: each point's pooled Q judged with its pooled error, the note saying which.
"$hopper" compare "$tmp/rep" "$tmp/rep" > "$tmp/rep_cmp.log" 2>&1 && grep -q "^point outlet_mm-14/point.flow_rate" "$tmp/rep_cmp.log" &&
  grep -q "2 sweep points: pooled Q compared with each point's pooled error" "$tmp/rep_cmp.log" && ok || bad "compare of replica sweeps: $(tail -5 "$tmp/rep_cmp.log")"
# The replica runs themselves: information only, the points judge.
# (a replica's flow rates are information; its other metrics are judged run against run)
grep -q "4 replica runs: their flow rates (each with its own block error) are information only" "$tmp/rep_cmp.log" &&
  grep -q "^outlet_mm-12_r0/outlet_flow.flow_rate.* info (replica of point outlet_mm-12" "$tmp/rep_cmp.log" &&
  ! grep -q "^outlet_mm-1[24]_r[01]/\(outlet_flow\|key_area\)\.flow_rate.* \(PASS\|FAIL\)" "$tmp/rep_cmp.log" &&
  ok || bad "replica runs judged: $(grep "outlet_mm-12_r0/outlet_flow.flow_rate" "$tmp/rep_cmp.log")"
# Emitted: every replica a job, the count in input/sweep.toml (the file's 3 replaced by the flag's 2).
"$hopper" sweep "$tmp/rep.toml" --replicas 2 --out "$tmp/rep_p" --emit parallel > /dev/null 2>&1 && ok || bad "--emit parallel with replicas"
[ "$(wc -l < "$tmp/rep_p/runs.jobs")" = 4 ] && [ "$(wc -l < "$tmp/rep_p/piles.jobs")" = 2 ] && grep -qx "replicas = 2" "$tmp/rep_p/input/sweep.toml" &&
  ok || bad "emitted replicas: $(cat "$tmp/rep_p/input/sweep.toml")"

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

# 3. GNU parallel: the emitted job lists, moved elsewhere, run for real, then the merge.
if command -v parallel > /dev/null; then
  "$hopper" sweep "$tmp/tiny.toml" --out "$tmp/p0" --emit parallel > "$tmp/p.log" 2>&1 && ok || bad "--emit parallel"
  mv "$tmp/p0" "$tmp/p"
  [ "$(wc -l < "$tmp/p/runs.jobs")" = 3 ] && [ "$(wc -l < "$tmp/p/piles.jobs")" = 1 ] && ok || bad "job lists"
  (cd / && JOBS=2 bash "$tmp/p/run_parallel.sh") > "$tmp/p_run.log" 2>&1 && ok || { bad "run_parallel.sh"; tail -5 "$tmp/p_run.log"; }
  rows_ok "$tmp/p/table.json" 3 && ok || bad "table after GNU parallel"
else
  echo "note: GNU parallel not installed (scripts/setup.sh installs it): --emit parallel not run"
fi

# 4. Slurm, through the stand-in sbatch and scontrol of tests/sweep/standin (each array task in
# turn; TERM at an emulated time limit; requeue). scripts/slurm_local.sh runs the real ones.
standin() {  # standin FOLDER [VAR=VALUE...]: submit.sh from elsewhere, with a fresh stand-in state
  local dir=$1; shift
  rm -rf "$tmp/standin"; mkdir -p "$tmp/standin"
  (cd / && env STANDIN_DIR="$tmp/standin" PATH="$root/tests/sweep/standin:$PATH" "$@" bash "$dir/submit.sh")
}
# 4a. The scheduler's requests from [slurm], the command line over it.
{ cat "$tmp/tiny.toml"; printf '[slurm]\ntime = "2:00:00"\nmem = "4G"\npartition = "short"\ndirectives = ["--qos=low"]\n'; } > "$tmp/slurm.toml"
"$hopper" sweep "$tmp/slurm.toml" --out "$tmp/sl0" --emit slurm --slurm-time=30:00 --slurm-pile-time=5 --slurm-account=proj7 \
  --slurm-directive=--constraint=avx2 --slurm-signal-lead=45 > "$tmp/sl.log" 2>&1 && ok || bad "--emit slurm: $(cat "$tmp/sl.log")"
for l in "--array=1-3" "--time=30:00" "--mem=4G" "--partition=short" "--account=proj7" "--qos=low" "--constraint=avx2" \
  "--signal=B:TERM@45" "--requeue" "--open-mode=append"; do
  grep -qx -- "#SBATCH $l" "$tmp/sl0/runs.sbatch" || bad "runs.sbatch lacks #SBATCH $l"
done
ok
grep -qx -- "#SBATCH --time=5" "$tmp/sl0/piles.sbatch" && grep -qx -- "#SBATCH --time=10" "$tmp/sl0/merge.sbatch" && ok || bad "pile or merge time"
[ "$(grep -c -- "--qos=low\|--constraint=avx2" "$tmp/sl0/runs.sbatch")" = 2 ] && ok || bad "a directive twice"
grep -q -- "--kill-on-invalid-dep=yes --dependency=afterok" "$tmp/sl0/submit.sh" && ok || bad "submit.sh dependencies"
# 4b. Moved after it was written: nothing names where it was made (the lock note aside), and it
# runs from elsewhere with the same results as the local sweep.
mv "$tmp/sl0" "$tmp/sl"
grep -rlF --exclude=.hopper.lock -- "$tmp/sl0" "$tmp/sl" && bad "emitted files name the folder they were written in" || ok
standin "$tmp/sl" > "$tmp/sl_run.log" 2>&1 && ok || { bad "submit.sh"; tail -5 "$tmp/sl_run.log"; }
rows_ok "$tmp/sl/table.json" 3 && ok || bad "table after the Slurm stand-in"
for d in outlet_mm-12 outlet_mm-14 outlet_mm-16; do
  $py tests/sweep/same_results.py "$tmp/s1/$d/results.json" "$tmp/sl/$d/results.json" || bad "moved Slurm sweep: $d"
done
ok
# Submitted again, with HOPPER relative to where submit.sh is typed: every run is skipped.
before=$(stat -c %Y "$tmp/sl/outlet_mm-12/results.json")
(cd "$(dirname "$hopper")" && env STANDIN_DIR="$tmp/standin" PATH="$root/tests/sweep/standin:$PATH" \
  HOPPER="./$(basename "$hopper")" bash "$tmp/sl/submit.sh") > "$tmp/sl_again.log" 2>&1 && ok || { bad "relative HOPPER"; tail -3 "$tmp/sl_again.log"; }
[ "$(stat -c %Y "$tmp/sl/outlet_mm-12/results.json")" = "$before" ] && ok || bad "a finished run was rerun by Slurm"
HOPPER=/nonexistent/hopper bash "$tmp/sl/submit.sh" > "$tmp/nohopper.log" 2>&1
[ $? = 2 ] && grep -q "no hopper binary at /nonexistent/hopper: set HOPPER" "$tmp/nohopper.log" && ok || bad "HOPPER not checked"
# 4c. The time limit: TERM every second (the stand-in's limit), checkpoint, requeue, resume. At
# most one requeue first: the task stops at its second limit, its checkpoint kept, the merge says
# so. The run needs more than 5 limits at any speed seen: 1.53 s simulated, 2.9e8 particle-steps,
# 6 s at the 5e7 particle-steps/s of this scene on one quiet core (0.33 s ended within two 2 s
# limits there); room for 200 requeues when loaded.
sed -e 's/= \[12, 14, 16\]/= [12]/' -e 's/"run.duration_s" = 0.3/"run.duration_s" = 1.5/' "$tmp/long.toml" > "$tmp/one.toml"
"$hopper" sweep "$tmp/one.toml" --out "$tmp/s4" --quiet > /dev/null 2>&1 && ok || bad "uninterrupted one.toml sweep failed"
limit=(STANDIN_TERM_JOB=hopper-runs STANDIN_TERM_AFTER_S=1)
"$hopper" sweep "$tmp/one.toml" --out "$tmp/tl" --emit slurm --slurm-max-requeues=1 > /dev/null 2>&1 && ok || bad "emit one.toml"
standin "$tmp/tl" "${limit[@]}" > "$tmp/tl_run.log" 2>&1
[ "$(grep -c "^hopper-runs .* start" "$tmp/standin/starts")" = 2 ] && ok || bad "not 2 starts: $(cat "$tmp/standin/starts")"
grep -q "requeued (1 of at most 1), it resumes" "$tmp"/tl/slurm-runs-*.out && grep -q "after 1 requeues: not requeued" "$tmp"/tl/slurm-runs-*.out &&
  ok || bad "requeue messages: $(cat "$tmp"/tl/slurm-runs-*.out)"
[ -e "$tmp/tl/outlet_mm-12/checkpoint.bin" ] && [ ! -e "$tmp/tl/outlet_mm-12/results.json" ] && ok || bad "capped run not left with its checkpoint"
$py -c "import json, sys; assert json.load(open(sys.argv[1]))[0]['error'] == 'interrupted (checkpoint)'" "$tmp/tl/table.json" &&
  ok || bad "merge does not list the capped run"
# Submitted again with room to requeue: it resumes until done, the same bits as the uninterrupted run.
"$hopper" sweep "$tmp/one.toml" --out "$tmp/tl" --emit slurm --slurm-max-requeues=200 > /dev/null 2>&1 && ok || bad "re-emit"
standin "$tmp/tl" "${limit[@]}" > "$tmp/tl_run2.log" 2>&1 && ok || bad "second submission"
[ "$(grep -c "interrupted at t = .*checkpoint written" "$tmp/tl/outlet_mm-12/log.txt")" -ge 3 ] && ok ||
  bad "fewer than 3 checkpoints at the limit: $(cat "$tmp/tl/outlet_mm-12/log.txt")"
rows_ok "$tmp/tl/table.json" 1 && ok || bad "table after requeues"
$py tests/sweep/same_results.py "$tmp/s4/outlet_mm-12/results.json" "$tmp/tl/outlet_mm-12/results.json" && ok ||
  bad "a run requeued at its time limit differs from the uninterrupted one"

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
# replicas: an integer in [1, 64], from the file and from the command line.
for v in 0 1.5 65 '"2"'; do
  expect2 "bad.toml: replicas: must be an integer in [1, 64]" "scene = \"$root/tests/scenes/small_hopper.toml\"
replicas = $v
[axes]
\"hopper.outlet_mm\" = [12]"
done
# [slurm] values, from the file and from the command line.
sc="scene = \"$root/tests/scenes/small_hopper.toml\"
[axes]
\"hopper.outlet_mm\" = [12]
[slurm]"
expect2 "slurm.time: '1:2:3:4' is not a Slurm time limit (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS" "$sc
time = \"1:2:3:4\""
expect2 "slurm.time: '1:75' is not a Slurm time limit" "$sc
time = \"1:75\""
expect2 "slurm.pile_time: '2-25' is not a Slurm time limit" "$sc
pile_time = \"2-25\""
expect2 "slurm.mem: '4GB' is not a Slurm memory size (a positive integer with K, M, G or T" "$sc
mem = \"4GB\""
expect2 "slurm.partition: 'a b' must be a Slurm name" "$sc
partition = \"a b\""
expect2 "slurm.directives[0]: '#SBATCH --qos=x': give the line's content without '#SBATCH'" "$sc
directives = [\"#SBATCH --qos=x\"]"
expect2 "slurm.directives[0]: '--array=1-9': --array is set by the emitted scripts" "$sc
directives = [\"--array=1-9\"]"
expect2 "slurm.signal_lead_s: must be an integer in [1, 65535]" "$sc
signal_lead_s = 0"
expect2 "slurm.tim: unknown key" "$sc
tim = \"10\""
expect2cli() {  # expect2cli PATTERN ARGS...: the command line's --slurm-* refused, nothing written
  local pat=$1; shift
  out=$("$hopper" sweep "$tmp/tiny.toml" --out "$tmp/badout" "$@" 2>&1); rc=$?
  [ "$rc" = 2 ] && echo "$out" | grep -qF -- "$pat" && [ ! -e "$tmp/badout" ] && ok || bad "bad flag ($pat): rc $rc: $out"
}
expect2cli "--slurm-time: '90m' is not a Slurm time limit" --emit slurm --slurm-time=90m
expect2cli "--slurm-mem: '0' is not a Slurm memory size" --emit slurm --slurm-mem=0
expect2cli "--slurm-account: 'a;b' must be a Slurm name" --emit slurm --slurm-account='a;b'
expect2cli "--slurm-directive: 'qos=long' must be one sbatch option" --emit slurm --slurm-directive=qos=long
expect2cli "--slurm-*: these set the scheduler's requests: give --emit slurm" --slurm-time=10
expect2cli "--slurm-*: these set the scheduler's requests: give --emit slurm" --emit parallel --slurm-mem=4G
expect2cli "slurm.signal_lead_s (or --slurm-signal-lead): 120 s must be shorter than the time limit slurm.time = 2 (120 s)" \
  --emit slurm --slurm-time=2
expect2cli "--slurm-max-requeues" --emit slurm --slurm-max-requeues=-1
expect2cli "--replicas: must be an integer in [1, 64]" --replicas 0
expect2cli "--replicas: must be an integer in [1, 64]" --replicas 65
expect2cli "Could not convert: --replicas = 1.5" --replicas 1.5
finish
