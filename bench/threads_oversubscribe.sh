#!/usr/bin/env bash
# Threads beyond the CPUs, and threads on a tiny scene (issue 22). Benchmark, not a test.
#  1. the paper's dense pile (bench/dense_pile.hpp, about 8,600 grains, outlet open):
#     --threads N+1 against N, N = the CPUs this process may use (nproc: the affinity mask).
#     N+1 is lowered to N (core/cpu_budget), so the target is N+1 within 1.2x of N.
#  2. a tiny hopper (tests/scenes/small_hopper.toml at 20 mm wide, about 90 grains), whole
#     `hopper run` (pour, settle, discharge) with 1, 2 and 3 threads: below
#     DemEngine::kParallelMinGrains it steps on one thread, so the target is no thread count
#     more than 10 % slower than one.
# BEFORE=1 also times what these guard against (--raw-threads and libgomp's default spin
# GOMP_SPINCOUNT=300000, i.e. the engine before issue 22) on the pile, N+1 threads.
# Each timing is the fastest of REPS (default 2); the machine may be shared: say so.
#
#   bench/threads_oversubscribe.sh      STEPS=1500 REPS=2 BEFORE=0
set -euo pipefail
cd "$(dirname "$0")/.."
bench=${BENCH_BIN:-build/bench/hopper_bench_run}
hopper=${HOPPER_BIN:-build/hopper}
for b in "$bench" "$hopper"; do [ -x "$b" ] || { echo "threads_oversubscribe: build $b first" >&2; exit 2; }; done
steps=${STEPS:-1500}
reps=${REPS:-2}
n=$(nproc)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tiny=(tests/scenes/small_hopper.toml --set hopper.width_mm=20 --set fill.fill_height_mm=30 --set run.transient_s=0.02
      --set run.duration_s=0.1 --no-snapshots --quiet)

best() { python3 -c "import sys; print(f'{min(map(float, sys.argv[1:])):.3f}')" "$@"; }
pile_wall() {  # pile_wall THREADS [extra args]: the step loop's wall seconds
  local t=$1
  shift
  nice -n "${NICE:-5}" "$bench" data/scenes/paper.toml --threads "$t" --steps "$steps" "$@" 2>>"$tmp/notes" |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["wall_s"])'
}
run_wall() {  # run_wall THREADS: the whole `hopper run`, wall seconds (CPU seconds of all threads to $tmp/cpu$1)
  python3 - "$@" >"$tmp/wc" <<PY
import resource, subprocess, sys, time
t = sys.argv[1]
t0 = time.monotonic()
with open("$tmp/run" + t + ".log", "w") as log, open("$tmp/notes", "a") as notes:
    subprocess.run(["nice", "-n", "${NICE:-5}", "$hopper", "run", *"${tiny[*]}".split(), "--threads", t,
                    "--out", "$tmp/run" + t], stdout=log, stderr=notes, check=True)
wall = time.monotonic() - t0
u = resource.getrusage(resource.RUSAGE_CHILDREN)
print(wall, u.ru_utime + u.ru_stime)
PY
  read -r wall cpu <"$tmp/wc"
  echo "$cpu" >>"$tmp/cpu$1"
  echo "$wall"
}

echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ), $n usable CPU(s) (nproc), load before: $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A w
for _ in $(seq "$reps"); do
  for t in "$n" $((n + 1)); do w[p$t]="${w[p$t]:-} $(pile_wall "$t")"; done
  for t in 1 2 3; do w[r$t]="${w[r$t]:-} $(run_wall "$t")"; done
done
pn=$(best ${w[p$n]}) pn1=$(best ${w[p$((n + 1))]})
r1=$(best ${w[r1]}) r2=$(best ${w[r2]}) r3=$(best ${w[r3]})
grains=$(python3 -c "import json; print(json.load(open('$tmp/run1/results.json'))['grains'])")
echo "pile (paper, $steps steps): $n threads ${pn} s, $((n + 1)) threads ${pn1} s, ratio $(python3 -c "print(f'{$pn1 / $pn:.2f}')") (target <= 1.2)"
echo "tiny ($grains grains, whole run): 1 thread ${r1} s, 2 threads ${r2} s ($(python3 -c "print(f'{$r2 / $r1:.2f}')")x), 3 threads ${r3} s ($(python3 -c "print(f'{$r3 / $r1:.2f}')")x) (target <= 1.10)"
c1=$(best $(cat "$tmp/cpu1")) c2=$(best $(cat "$tmp/cpu2")) c3=$(best $(cat "$tmp/cpu3"))
echo "tiny, CPU s of all threads (less load-sensitive): 1 thread ${c1}, 2 threads ${c2} ($(python3 -c "print(f'{$c2 / $c1:.2f}')")x), 3 threads ${c3} ($(python3 -c "print(f'{$c3 / $c1:.2f}')")x)"
if [ "${BEFORE:-0}" = 1 ]; then
  raw=$(GOMP_SPINCOUNT=300000 pile_wall $((n + 1)) --raw-threads)
  echo "before (raw $((n + 1)) threads, spinning waits): pile ${raw} s, $(python3 -c "print(f'{$raw / $pn:.2f}')")x of $n threads"
fi
echo "notes on stderr: $(sort -u "$tmp/notes" | tr '\n' ' ')"
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg); a shared machine: these timings are noisy"
