#!/usr/bin/env bash
# Side-by-side timing of two builds of bench/hopper_bench_run on the same dense discharge
# (the paper scene's pile, bench/dense_pile.hpp), interleaved A B A B ... so that load from
# other work hits both alike. Prints each run and the ratio of the medians (B / A).
#   bench/ab_compare.sh OLD_BIN NEW_BIN [steps=5000] [rounds=3] [threads=1]
set -euo pipefail
cd "$(dirname "$0")/.."
a=$1 b=$2 steps=${3:-5000} rounds=${4:-3} threads=${5:-1}
scene=${BENCH_SCENE:-data/scenes/paper.toml}
ra=() rb=()
for r in $(seq 1 "$rounds"); do
  for side in a b; do
    bin=$a; [ "$side" = b ] && bin=$b
    v=$(OMP_NUM_THREADS=$threads "$bin" "$scene" --steps "$steps" --threads "$threads" |
        python3 -c "import json,sys; print(json.load(sys.stdin)['particle_steps_per_s'])")
    echo "round $r $side: $v particle-steps/s" >&2
    if [ "$side" = a ]; then ra+=("$v"); else rb+=("$v"); fi
  done
done
python3 - "${ra[*]}" "${rb[*]}" <<'PY'
import statistics, sys
a = [float(x) for x in sys.argv[1].split()]; b = [float(x) for x in sys.argv[2].split()]
ma, mb = statistics.median(a), statistics.median(b)
print(f"A (old) median {ma:.4g}, B (new) median {mb:.4g} particle-steps/s; B/A = {mb / ma:.3f} "
      f"(spread A {min(a):.3g}-{max(a):.3g}, B {min(b):.3g}-{max(b):.3g})")
PY
