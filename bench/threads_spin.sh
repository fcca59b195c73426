#!/usr/bin/env bash
# How OpenMP threads wait between the three regions of a step (issue 21, thread scaling):
# the dense pile on 2 threads under libgomp's wait settings (passive: sleep at once;
# GOMP_SPINCOUNT=N: spin N pause loops, then sleep; active: spin forever), on a quiet
# machine and with 1 and 2 busy processes beside it (`yes`, each a whole core's demand),
# against 1 thread in the same state. Rounds interleave the settings. Writes
# data/bench/threads_spin_<machine>.txt.
#
#   bench/threads_spin.sh [steps] [rounds]   (default 4000 steps, 3 rounds)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-4000}
rounds=${2:-3}
machine=${BENCH_MACHINE:-$(hostname -s)}
scene=${BENCH_SCENE:-data/scenes/paper.toml}
bash scripts/build.sh >/dev/null
bin=build/bench/hopper_bench_run
out=$(mktemp)
hogs=()
stop_hogs() { for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done; hogs=(); }
trap 'stop_hogs; rm -f "$out"' EXIT
run() {  # $1: env assignment, $2: threads
  env "$1" "$bin" "$scene" --steps "$steps" --threads "$2" |
    python3 -c "import json,sys; print(json.load(sys.stdin)['particle_steps_per_s'])"
}
settings=("OMP_WAIT_POLICY=passive" "GOMP_SPINCOUNT=300" "GOMP_SPINCOUNT=1000" "GOMP_SPINCOUNT=10000" "OMP_WAIT_POLICY=active")
echo "# bench/threads_spin.sh $steps $rounds on $machine ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) CPUs), $(date -u +%F)" >"$out"
echo "busy_processes,setting,round,two_threads,one_thread,ratio" >>"$out"
for nhog in 0 1 2; do
  stop_hogs
  for _ in $(seq 1 "$nhog"); do yes >/dev/null & hogs+=($!); done
  for r in $(seq 1 "$rounds"); do
    one=$(run OMP_WAIT_POLICY=passive 1)
    for s in "${settings[@]}"; do
      two=$(run "$s" 2)
      python3 -c "import sys; print(f'$nhog,$s,$r,{float(sys.argv[1]):.4g},{float(sys.argv[2]):.4g},{float(sys.argv[1]) / float(sys.argv[2]):.3f}')" \
        "$two" "$one" | tee -a "$out" >&2
    done
  done
done
stop_hogs
python3 - "$out" >>"$out" <<'EOF'
import collections, statistics, sys
m = collections.defaultdict(list)
for l in open(sys.argv[1]):
    p = l.strip().split(",")
    if len(p) == 6 and p[0].isdigit():
        m[(p[0], p[1])].append(float(p[5]))
print("# median of 2 threads / 1 thread:")
for (h, s), v in sorted(m.items()):
    print(f"# busy {h}: {s:24s} {statistics.median(v):.3f} ({min(v):.3f}-{max(v):.3f})")
EOF
mkdir -p data/bench
cp "$out" "data/bench/threads_spin_$machine.txt"
grep '^# busy' "$out"
