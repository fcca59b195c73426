#!/usr/bin/env bash
# Adaptive replicas (issue 20 point 2, physics.md §6.11) on the tiny sweep of test_sweep.sh, two
# outlets: start at 2 piles, target 10 % relative pooled error of the outlet Q, cap 4 runs. On
# these piles D = 14 meets the target at 3 (8.1 %), D = 12 has an unsteady replica 0, which is
# no replica of N but a run of the cap, and stops at the cap with 3 replicas of 4 runs (12.1 %).
# Then: killed after its first results.json and run again, the same table; a second call after
# completion, the same bytes; replica r the seed of a fixed-N sweep's replica r; bad keys exit 2.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
root=$(pwd)
source tests/harness.sh
py=/usr/bin/python3
sed -e "s|^scene = .*|scene = \"$root/tests/scenes/small_hopper.toml\"|" -e 's/= \[12, 14, 16\]/= [12, 14]/' -e 's/^jobs = 3/jobs = 2/' \
  tests/sweep/tiny.toml > "$tmp/fixed.toml"
printf 'replicas = 2\nreplicas_target = 0.1\nreplicas_max = 4\nreplicas_quantity = "outlet_flow"\n' | cat - "$tmp/fixed.toml" > "$tmp/ad.toml"

# 1. Uninterrupted: points end with different N; table.json/.csv/.md say how and why each stopped.
"$hopper" sweep "$tmp/ad.toml" --out "$tmp/a1" > "$tmp/a1.log" 2> "$tmp/a1.err" && ok || { bad "adaptive sweep failed"; tail -5 "$tmp/a1.err"; }
$py -c "
import json, sys
t = json.load(open(sys.argv[1]))
assert [r['name'] for r in t] == ['outlet_mm-12_r0', 'outlet_mm-12_r1', 'outlet_mm-12_r2', 'outlet_mm-12_r3',
                                  'outlet_mm-14_r0', 'outlet_mm-14_r1', 'outlet_mm-14_r2'], [r['name'] for r in t]
for r in t:
    a = r['adaptive']
    assert a['quantity'] == 'outlet_flow' and a['target'] == 0.1 and a['max'] == 4, a
    p = r['point_flow']
    assert a['replicas'] == p['replicas'] and abs(a['rel_err'] - p['err'] / abs(p['mean'])) < 1e-12, (a, p)
a12, a14 = t[0]['adaptive'], t[4]['adaptive']
assert (a12['stopped'], a12['runs'], a12['replicas']) == ('cap', 4, 3) and a12['rel_err'] > 0.1, a12
assert not t[0]['steady'] and all(r['steady'] for r in t[1:]), 'replica 0 of D = 12 is the unsteady one'
assert (a14['stopped'], a14['runs'], a14['replicas']) == ('target', 3, 3) and a14['rel_err'] <= 0.1, a14
" "$tmp/a1/table.json" && ok || bad "adaptive table.json"
[ "$(tail -1 "$tmp/a1.log")" = "adaptive replicas: 1 of 2 points met the target 0.1 (relative pooled error of outlet_flow); 1 stopped at the cap of 4 runs" ] &&
  ok || bad "last line: $(tail -1 "$tmp/a1.log")"
grep -q "^| outlet_mm-14 | 3 | 3 | 0.08[0-9]* | target |$" "$tmp/a1/table.md" && grep -q "^| outlet_mm-12 | 3 | 4 | 0.1[0-9]* | cap |$" "$tmp/a1/table.md" &&
  ok || bad "table.md: $(grep -A4 '^Adaptive' "$tmp/a1/table.md")"
head -1 "$tmp/a1/table.csv" | grep -q ",dir,adaptive_quantity,adaptive_target,adaptive_max,adaptive_runs,adaptive_replicas,adaptive_rel_err,adaptive_stop$" &&
  grep -q "^outlet_mm-14_r2,.*,outlet_flow,0.1,4,3,3,0.08[0-9]*,target$" "$tmp/a1/table.csv" && ok || bad "table.csv: $(head -2 "$tmp/a1/table.csv")"
[ "$(grep -c "need one more pile" "$tmp/a1.err")" = 2 ] && ok || bad "not 2 rounds of more piles: $(cat "$tmp/a1.err")"
# Replica r is the pile of a fixed-N sweep's replica r: the same seeds as --replicas 4 emits.
"$hopper" sweep "$tmp/fixed.toml" --replicas 4 --out "$tmp/f4" --emit parallel > /dev/null 2>&1 && ok || bad "emit fixed N = 4"
$py -c "
import json, re, sys
t = json.load(open(sys.argv[1]))
jobs = open(sys.argv[2]).read().splitlines()
for r in t:
    line = [j for j in jobs if j.startswith('mkdir -p %s ' % r['name'])]
    assert len(line) == 1, (r['name'], line)
    assert 'scene.seed=%d ' % r['seed'] in line[0], (r['name'], r['seed'], line[0])
" "$tmp/a1/table.json" "$tmp/f4/runs.jobs" && ok || bad "adaptive replica seeds differ from the fixed-N sweep's"
# A second call after completion: nothing rerun, the same bytes.
cp "$tmp/a1/table.json" "$tmp/a1_table.json"; cp "$tmp/a1/table.md" "$tmp/a1_table.md"
"$hopper" sweep "$tmp/ad.toml" --out "$tmp/a1" --quiet > /dev/null 2>&1 && cmp -s "$tmp/a1/table.json" "$tmp/a1_table.json" &&
  cmp -s "$tmp/a1/table.md" "$tmp/a1_table.md" && ok || bad "a second call after completion changed the table"
"$hopper" sweep "$tmp/ad.toml" --out "$tmp/a1" --merge --quiet > /dev/null 2>&1 && cmp -s "$tmp/a1/table.json" "$tmp/a1_table.json" &&
  ok || bad "--merge of the finished adaptive sweep differs"

# 2. Killed (SIGINT to the group, as Ctrl-C) once its first results.json is written, run again:
# the table of the uninterrupted sweep (every byte but wall_s, each run's own timing).
setsid "$hopper" sweep "$tmp/ad.toml" --out "$tmp/a2" --quiet > "$tmp/a2.log" 2>&1 &
pid=$!
for _ in $(seq 1 1200); do
  ls "$tmp"/a2/*/results.json > /dev/null 2>&1 && break
  sleep 0.05
done
kill -INT -- -"$pid" 2>/dev/null
wait "$pid"
rc=$?
[ "$rc" = 130 ] && ok || bad "killed adaptive sweep exited $rc, not 130: $(tail -3 "$tmp/a2.log")"
[ ! -e "$tmp/a2/table.json" ] && [ "$(ls "$tmp"/a2/*/results.json | wc -l)" -lt 7 ] && ok || bad "the kill came after the sweep ended"
"$hopper" sweep "$tmp/ad.toml" --out "$tmp/a2" --quiet > "$tmp/a2b.log" 2>&1 && ok || { bad "resumed adaptive sweep failed"; tail -5 "$tmp/a2b.log"; }
$py -c "
import json, sys
def load(p):
    t = json.load(open(p))
    for r in t: r['wall_s'] = None
    return json.dumps(t, sort_keys=True)
assert load(sys.argv[1]) == load(sys.argv[2])
" "$tmp/a1/table.json" "$tmp/a2/table.json" && ok || bad "resumed adaptive table differs: $(diff "$tmp/a1/table.json" "$tmp/a2/table.json" | head -6)"
for d in "$tmp"/a1/outlet_mm-*/; do
  $py tests/sweep/same_results.py "$d/results.json" "$tmp/a2/$(basename "$d")/results.json" || bad "resumed run differs: $d"
done
ok

# 3. Bad values: exit 2 naming the file, the key and the limit; nothing written.
expect2() {  # expect2 PATTERN FILE_CONTENT [FLAGS...]
  local pat=$1 body=$2; shift 2
  printf '%s\n' "$body" | cat - "$tmp/fixed.toml" > "$tmp/bad.toml"
  out=$("$hopper" sweep "$tmp/bad.toml" --out "$tmp/badout" "$@" 2>&1); rc=$?
  [ "$rc" = 2 ] && echo "$out" | grep -qF -- "$pat" && [ ! -e "$tmp/badout" ] && ok || bad "bad ($pat): rc $rc: $out"
}
expect2 "bad.toml: replicas_target: must be a number in (0, 1]" "replicas_target = 0
replicas_max = 4"
expect2 "bad.toml: replicas_target: must be a number in (0, 1]" "replicas_target = \"x\"
replicas_max = 4"
expect2 "bad.toml: replicas_max: 2 is below replicas = 3: must be an integer in [3, 64]" "replicas = 3
replicas_target = 0.1
replicas_max = 2"
expect2 "bad.toml: replicas_max: must be an integer in [replicas, 64]" "replicas_target = 0.1
replicas_max = 65"
expect2 "bad.toml: replicas_max: missing: replicas_target needs a cap" "replicas_target = 0.1"
expect2 "bad.toml: replicas_quantity: must be \"outlet_flow\" or \"key_area_flow\"" "replicas_target = 0.1
replicas_max = 4
replicas_quantity = \"packing\""
expect2 "--replicas-target: must be a number in (0, 1]" "replicas_max = 4" --replicas-target 0
expect2 "--replicas-target: must be a number in (0, 1]" "replicas_max = 4" --replicas-target nan
expect2 "bad.toml: replicas_max: 2 is below 3: a point stops on replicas_target only with at least 3" "replicas_target = 0.1
replicas_max = 2"
expect2 "--replicas-max: must be an integer in [1, 64]" "replicas_target = 0.1" --replicas-max 65
for e in parallel slurm; do
  expect2 "bad.toml: replicas_target (or --replicas-target): adaptive replicas cannot be emitted (--emit $e)" \
    "replicas_target = 0.1
replicas_max = 4" --emit "$e"
done
expect2 "run the sweep locally, or emit it with fixed replicas" "" --emit parallel --replicas-target 0.1 --replicas-max 4
finish
