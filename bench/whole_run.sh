#!/usr/bin/env bash
# Times our DEM engine on a dense discharge of the paper's scene: the pile of
# bench/dense_pile.hpp (no pour), outlet opened at step 0, a fixed number of steps, with
# 1 and 2 threads. Writes data/bench/<machine>.csv and data/bench/<machine>_env.txt.
#
#   bench/whole_run.sh [steps]            (default 20000 steps, about 9,000 grains)
#   BENCH_MACHINE=name  file name for the results (default: hostname -s)
#   BENCH_SCENE=path    scene (default data/scenes/paper.toml)
#   BENCH_THREADS="1 2" thread counts
#   BENCH_SET="a.b=v ..." scene overrides passed as --set
#
# wall_s is the step loop's wall-clock time (pile building and start-up excluded, as in
# LAMMPS's "Loop time"); peak_rss_mb is the whole process's (GNU time -v).
set -euo pipefail
cd "$(dirname "$0")/.."

steps=${1:-20000}
machine=${BENCH_MACHINE:-$(hostname -s)}
scene=${BENCH_SCENE:-data/scenes/paper.toml}
threads=${BENCH_THREADS:-1 2}
sets=()
for kv in ${BENCH_SET:-}; do sets+=(--set "$kv"); done

[ -x /usr/bin/time ] || { echo "whole_run: /usr/bin/time (GNU time) is needed: apt-get install time" >&2; exit 2; }
bash scripts/build.sh >/dev/null
bin=build/bench/hopper_bench_run
[ -x "$bin" ] || { echo "whole_run: $bin was not built (is libbenchmark-dev installed? scripts/setup.sh)" >&2; exit 2; }

mkdir -p data/bench
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
csv=data/bench/$machine.csv
env_txt=data/bench/${machine}_env.txt
load_before=$(cut -d' ' -f1-3 /proc/loadavg)

echo "engine,threads,grains,steps,wall_s,particle_steps_per_s,peak_rss_mb" >"$tmp/out.csv"
for t in $threads; do
  echo "whole_run: $steps steps, $t thread(s) ..." >&2
  OMP_NUM_THREADS=$t /usr/bin/time -v -o "$tmp/time_$t.txt" \
    nice -n 5 "$bin" "$scene" "${sets[@]}" --steps "$steps" --threads "$t" >"$tmp/run_$t.json"
  python3 - "$tmp/run_$t.json" "$tmp/time_$t.txt" >>"$tmp/out.csv" <<'EOF'
import json, re, sys
j = json.load(open(sys.argv[1]))
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(sys.argv[2]).read()).group(1))
print(f"{j['engine']},{j['threads']},{j['grains']},{j['steps']},{j['wall_s']:.4f},"
      f"{j['particle_steps_per_s']:.6g},{rss_kb / 1024:.1f}")
EOF
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
mv "$tmp/out.csv" "$csv"

{
  echo "machine: $machine ($(hostname -s))"
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "version: $(git describe --always --dirty --tags 2>/dev/null || echo unknown)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc --all) cores"
  echo "compiler: $(c++ --version | head -1); flags: Release -O3 (portable, no -march=native)"
  echo "load average (1, 5, 15 min) before: $load_before; after: $load_after"
  echo "  (other work on the machine slows these timings, the 2-thread ones most)"
  echo "scene: $scene ${BENCH_SET:-}; steps: $steps; outlet open at step 0"
  echo "runs (hopper_bench_run JSON):"
  for t in $threads; do sed 's/^/  /' "$tmp/run_$t.json"; done
} >"$env_txt"

echo "whole_run: wrote $csv and $env_txt" >&2
cat "$csv"
