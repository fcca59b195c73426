#!/usr/bin/env bash
# The grain count from which 2 OpenMP threads beat 1 (DemEngine::kParallelMinGrains).
# Closed dense piles of the paper's mixture (bench/dense_pile.hpp) of N grains, stepped
# with 1 and 2 threads as asked (--raw-threads: neither the CPU budget nor the threshold
# applies), about the same particle-steps per run, so each run takes about 0.5 s on one
# thread; the thread counts alternate, REPS times, and the fastest of each is kept.
# Prints "grains steps t1_s t2_s t1/t2" (> 1: two threads pay).
#
#   bench/threads_crossover.sh            BENCH_GRAINS="64 128 ..." REPS=2 PS=1.2e7
#   NICE=-20 (root): a CFS weight that gets these short runs near-quiet cores on a busy
#   machine (default 5). OMP_WAIT_POLICY / GOMP_SPINCOUNT: unset, the runs wait as `hopper` does (GOMP_SPINCOUNT=300).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BENCH_BIN:-build/bench/hopper_bench_run}
[ -x "$bin" ] || { echo "threads_crossover: build $bin first (cmake --build build --target hopper_bench_run)" >&2; exit 2; }
grains=${BENCH_GRAINS:-64 128 256 512 1024 2048 4096}
reps=${REPS:-2}
ps=${PS:-1.2e7}
echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg); wait policy: ${OMP_WAIT_POLICY:-hopper default (GOMP_SPINCOUNT=300 unless set)}${GOMP_SPINCOUNT:+, GOMP_SPINCOUNT=$GOMP_SPINCOUNT}"
echo "grains steps t1_s t2_s t1/t2"
for n in $grains; do
  steps=$(python3 -c "print(max(200, int($ps / $n)))")
  best1=1e9 best2=1e9
  for _ in $(seq "$reps"); do
    for t in 1 2; do
      w=$(nice -n "${NICE:-5}" "$bin" data/scenes/paper.toml --set fill.grain_count="$n" --closed --raw-threads \
            --threads "$t" --steps "$steps" | python3 -c 'import json,sys; print(json.load(sys.stdin)["wall_s"])')
      if [ "$t" = 1 ]; then best1=$(python3 -c "print(min($best1, $w))"); else best2=$(python3 -c "print(min($best2, $w))"); fi
    done
  done
  python3 -c "print(f'$n $steps {$best1:.3f} {$best2:.3f} {$best1 / $best2:.2f}')"
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
