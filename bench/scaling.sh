#!/usr/bin/env bash
# Thread and process scaling on the dense pile of bench/lammps_compare.sh (issue 21):
# per round, interleaved, (a) one process on 1 thread, (b) one process on 2 threads,
# (c) two 1-thread processes at once (what a sweep with --jobs 2 does). Rates are the
# step loop's wall-clock particle-steps/s (pile building excluded). Prints one line per
# round and the medians of 2 threads / 1 and (sum of the two processes) / 1; writes
# data/bench/scaling_<machine>.txt. Run it on an otherwise idle machine: a third
# process on 2 cores halves whichever thread it lands on.
#
#   bench/scaling.sh [steps] [rounds]     (default 10000 steps, 3 rounds)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-10000}
rounds=${2:-3}
machine=${BENCH_MACHINE:-$(hostname -s)}
scene=${BENCH_SCENE:-data/scenes/paper.toml}
bash scripts/build.sh >/dev/null
bin=build/bench/hopper_bench_run
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rate() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['particle_steps_per_s'])" "$1"; }
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
{
  echo "# bench/scaling.sh $steps $rounds on $machine ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) CPUs), $(date -u +%F)"
  echo "# scene $scene; wall-clock particle-steps/s of the step loop"
  echo "round,one_thread,two_threads,two_processes_a,two_processes_b,threads_ratio,processes_ratio"
} >"$tmp/out.txt"
for r in $(seq 1 "$rounds"); do
  "$bin" "$scene" --steps "$steps" --threads 1 >"$tmp/t1.json"
  "$bin" "$scene" --steps "$steps" --threads 2 >"$tmp/t2.json"
  "$bin" "$scene" --steps "$steps" --threads 1 >"$tmp/pa.json" &
  pa=$!
  "$bin" "$scene" --steps "$steps" --threads 1 >"$tmp/pb.json"
  wait "$pa"
  python3 - "$r" "$(rate "$tmp/t1.json")" "$(rate "$tmp/t2.json")" "$(rate "$tmp/pa.json")" "$(rate "$tmp/pb.json")" \
    >>"$tmp/out.txt" <<'EOF'
import sys
r, t1, t2, a, b = sys.argv[1], *map(float, sys.argv[2:])
print(f"{r},{t1:.4g},{t2:.4g},{a:.4g},{b:.4g},{t2 / t1:.3f},{(a + b) / t1:.3f}")
EOF
  tail -1 "$tmp/out.txt" >&2
done
python3 - "$tmp/out.txt" "$load_before" "$(cut -d' ' -f1-3 /proc/loadavg)" >>"$tmp/out.txt" <<'EOF'
import statistics, sys
rows = [l.split(",") for l in open(sys.argv[1]) if l[0].isdigit()]
th = [float(x[5]) for x in rows]
pr = [float(x[6]) for x in rows]
print(f"median: 2 threads / 1 thread = {statistics.median(th):.3f} (range {min(th):.3f}-{max(th):.3f}); "
      f"2 processes / 1 = {statistics.median(pr):.3f} (range {min(pr):.3f}-{max(pr):.3f}); target >= 1.9 each")
print(f"load average before: {sys.argv[2]}; after: {sys.argv[3]}")
EOF
mkdir -p data/bench
cp "$tmp/out.txt" "data/bench/scaling_$machine.txt"
tail -2 "$tmp/out.txt"
