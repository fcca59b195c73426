#!/usr/bin/env bash
# One command per output folder (issue 22): a run holds OUT/.hopper.lock; a second run into
# OUT is refused (exit 2) naming the holder's pid and writes nothing; the kernel drops the
# lock of a run killed with -9, so the next run goes ahead; the lock file is not taken for
# results. And the thread budget: --threads beyond the usable CPUs is lowered with a note,
# giving the bits of --threads 1; a run's OpenMP threads spin briefly (GOMP_SPINCOUNT=300), then sleep.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
source tests/harness.sh
scene=tests/scenes/small_hopper.toml
tiny=(--set fill.fill_height_mm=15 --set run.transient_s=0.01 --set run.duration_s=0.02 --no-snapshots --quiet)
dir=$tmp/out

# A long run in the background: it takes the lock before its pour starts.
"$hopper" run "$scene" --set run.duration_s=1000 --no-snapshots --quiet --out "$dir" >"$tmp/first.log" 2>&1 &
first=$!
for _ in $(seq 200); do grep -qs "^pid $first " "$dir/.hopper.lock" && break; sleep 0.1; done
grep -qs "^pid $first on host $(hostname) since .*: .*hopper run $scene" "$dir/.hopper.lock" && ok ||
  bad "the lock file does not name the holder: $(cat "$dir/.hopper.lock" 2>&1)"
if [ -z "${OMP_WAIT_POLICY:-}${GOMP_SPINCOUNT:-}" ]; then
  tr '\0' '\n' <"/proc/$first/environ" | grep -qx "GOMP_SPINCOUNT=300" && ok ||
    bad "the run did not re-execute itself with GOMP_SPINCOUNT=300"
fi

expect 2 "in use by another hopper command (pid $first on host" -- "$hopper" run "$scene" "${tiny[@]}" --out "$dir"
echo "$out" | grep -q "^error: --out $dir: " && ok || bad "the refusal does not open with 'error: --out $dir:': $out"
expect 2 "pid $first" -- "$hopper" fill "$scene" --out "$dir/"  # the same folder, spelled otherwise
[ ! -e "$dir/results.json" ] && [ ! -e "$dir/fill.json" ] && ok || bad "a refused run wrote results"
grep -qs "^pid $first " "$dir/.hopper.lock" && ok || bad "a refused run overwrote the holder's lock note"
kill -0 "$first" 2>/dev/null && ok || bad "the first run died: $(tail -3 "$tmp/first.log")"

# kill -9: no handler runs, yet the lock goes with the process.
kill -9 "$first"
wait "$first" 2>/dev/null
expect 0 "results in $dir/results.json" -- "$hopper" run "$scene" "${tiny[@]}" --out "$dir"
[ -e "$dir/.hopper.lock" ] && ! grep -qs "^pid $first " "$dir/.hopper.lock" && ok ||
  bad "the lock file still names the killed run"
# A finished run has let go too, and the lock file is no run result.
expect 0 "results in $dir/results.json" -- "$hopper" run "$scene" "${tiny[@]}" --seed 2 --out "$dir"
expect 0 "" -- "$hopper" compare "$dir" "$dir"
[ "$(find "$dir" -maxdepth 1 -name '.*' -type f)" = "$dir/.hopper.lock" ] && ok || bad "unexpected dot files in $dir"

# A refused command that made the folder takes it away again, lock file and all.
expect 2 "pile" -- "$hopper" run "$scene" "${tiny[@]}" --set hopper.width_mm=30 --pile "$dir/pile.bin" --out "$tmp/new/deep"
[ ! -e "$tmp/new" ] && ok || bad "a refused run left $(find "$tmp/new") behind"

# Threads: a request beyond the usable CPUs is lowered with one note and changes no bit.
cpus=$(python3 -c 'import os; print(len(os.sched_getaffinity(0)))')
ask=$((cpus + 1))
"$hopper" run "$scene" "${tiny[@]}" --threads 1 --out "$tmp/t1" >/dev/null 2>"$tmp/t1.err" && ok || bad "threads 1 run failed"
"$hopper" run "$scene" "${tiny[@]}" --threads "$ask" --out "$tmp/tn" >/dev/null 2>"$tmp/tn.err" && ok ||
  bad "threads $ask run failed: $(cat "$tmp/tn.err")"
# Other warnings (a window too short to see a clog) may follow: only the lowering notes count.
grep -q "^hopper: --threads $ask lowered to [0-9]*: " "$tmp/tn.err" && [ "$(grep -c "lowered" "$tmp/tn.err")" = 1 ] && ok ||
  bad "no single lowering note for --threads $ask on $cpus CPU(s): $(cat "$tmp/tn.err")"
! grep -q "threads" "$tmp/t1.err" && ok || bad "a note for --threads 1: $(cat "$tmp/t1.err")"
python3 - "$tmp/t1/results.json" "$tmp/tn/results.json" <<'EOF' && ok || bad "--threads $ask changed the results"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for r in (a, b):
    for k in ("timing", "threads", "threads_used", "wall_s", "created"):
        r.pop(k, None)
sys.exit(a != b)
EOF
# The tiny scene (under DemEngine::kParallelMinGrains) steps on one thread whatever was asked,
# and its results say so: threads = the (lowered) request, threads_used = 1.
python3 - "$tmp/tn/results.json" "$cpus" <<'EOF' && ok || bad "threads / threads_used of the tiny run: $(grep -o '"threads[a-z_]*": [0-9]*' "$tmp/tn/results.json")"
import json, sys
r = json.load(open(sys.argv[1]))
sys.exit(not (r["threads"] == int(sys.argv[2]) and r["threads_used"] == 1))
EOF
finish
