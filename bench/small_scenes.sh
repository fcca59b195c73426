#!/usr/bin/env bash
# Per-step fixed costs on small scenes (issue 21.4): what a step costs outside the contact
# work at about 100, 400 and 8,559 grains, for two builds side by side (A B A B ...: load
# from other work hits both alike).
# - 104 grains (tests/scenes/small_hopper.toml, fill 28 mm) and 408 grains (the clogging
#   study's data/clogging/scene.toml, clog detection on): `hopper run` from a settled pile,
#   as a clogging study's runs start: the whole loop with its samples and observers.
# - 8,559 grains: hopper_bench_run on the paper pile (bench/dense_pile.hpp), the engine alone;
#   a sample's observers at this size are in bench_kernels (BM_Snapshot, BM_PackingFraction,
#   BM_OutletFlow), once per sample of 10,000 steps.
# Each run under `perf record -e cpu-clock` (the VM has no hardware counters); its samples
# classed by symbol (bench/perf_classes.py): contact work (pair pass, gather + walls +
# kick, drift), neighbour lists, OpenMP runtime + kernel, allocation, the rest of the loop.
# Prints one line per run and the medians; CPU microseconds per step from getrusage.
#   bench/small_scenes.sh BUILD_A BUILD_B [rounds=3] [work=/tmp/small_scenes]
set -euo pipefail
cd "$(dirname "$0")/.."
a=$1 b=$2 rounds=${3:-3} w=${4:-/tmp/small_scenes}
mkdir -p "$w"
s100=(tests/scenes/small_hopper.toml --set fill.fill_height_mm=28)
s400=(data/clogging/scene.toml --set clog.detect=true --set run.duration_s=0.4)
[ -e "$w/p100/pile.bin" ] || "$a/hopper" fill "${s100[@]}" --out "$w/p100" --quiet
[ -e "$w/p400/pile.bin" ] || "$a/hopper" fill "${s400[@]}" --out "$w/p400" --quiet
one() {  # one SIDE BUILD SCENE ROUND: a line "SCENE SIDE us_per_step shares..."
  local side=$1 build=$2 scene=$3 r=$4 out="$w/$3-$1-$4"
  rm -rf "$out" && mkdir -p "$out"
  local cmd steps
  case $scene in
    100) cmd=("$build/hopper" run "${s100[@]}" --pile "$w/p100/pile.bin" --no-snapshots --out "$out/run" --quiet) ;;
    400) cmd=("$build/hopper" run "${s400[@]}" --pile "$w/p400/pile.bin" --no-snapshots --out "$out/run" --quiet) ;;
    9000) cmd=("$build/bench/hopper_bench_run" data/scenes/paper.toml --steps 3000 --threads 1) ;;
  esac
  nice -n 5 perf record -q -e cpu-clock -F 2000 -o "$out/perf.data" -- /usr/bin/time -f "%U %S" -o "$out/cpu.txt" \
    "${cmd[@]}" > "$out/stdout.txt" 2> "$out/stderr.txt"
  case $scene in
    100) steps=$(( (100000 + 300000) )) ;;   # transient 0.1 s + measured 0.3 s at dt 1e-6
    400) steps=$(( (600000) / 3 )) ;;        # transient 0.2 s + measured 0.4 s at dt 3e-6
    9000) steps=3000 ;;
  esac
  perf report -i "$out/perf.data" --no-children --sort dso,sym --stdio -g none 2> /dev/null |
    python3 bench/perf_classes.py "$scene" "$side" "$r" "$(cat "$out/cpu.txt")" "$steps"
}
for r in $(seq 1 "$rounds"); do
  for scene in 100 400 9000; do
    one A "$a" $scene "$r"
    one B "$b" $scene "$r"
  done
done | tee "$w/lines.txt"
python3 bench/perf_classes.py --summary < "$w/lines.txt"
