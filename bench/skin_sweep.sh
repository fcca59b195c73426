#!/usr/bin/env bash
# Measures two techniques of issue 4 on the dense paper-scene pile: the Verlet skin and
# the spatial sort interval. Reports particle-steps per CPU second (robust on a shared
# machine) and list builds, one thread. Usage: bench/skin_sweep.sh [steps]
# Writes data/bench/skin_sort_<machine>.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-20000}
machine=${BENCH_MACHINE:-$(hostname -s)}
run=build/bench/hopper_bench_run
[ -x "$run" ] || bash scripts/build.sh >/dev/null
out=data/bench/skin_sort_${machine}.txt
{
  echo "skin and sort sweep: paper scene dense pile, outlet open, $steps steps, 1 thread; $(date -u +%FT%TZ)"
  echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  printf "%-28s %16s %12s %8s\n" setting "p-steps/cpu-s" builds pairs
  for set in "neighbor.skin_fraction=0.05" "neighbor.skin_fraction=0.1" "neighbor.skin_fraction=0.2" \
             "neighbor.skin_fraction=0.4" "neighbor.skin_fraction=0.8" \
             "neighbor.sort_interval_builds=0" "neighbor.sort_interval_builds=1" "neighbor.sort_interval_builds=20"; do
    json=$(nice -n 5 "$run" --steps "$steps" --threads 1 --set "$set" 2>/dev/null)
    rate=$(echo "$json" | sed -n 's/.*"particle_steps_per_cpu_s": \([0-9.e+]*\).*/\1/p')
    builds=$(echo "$json" | sed -n 's/.*"list_builds": \([0-9]*\).*/\1/p')
    pairs=$(echo "$json" | sed -n 's/.*"pairs": \([0-9]*\).*/\1/p')
    printf "%-28s %16.4g %12s %8s\n" "$set" "$rate" "$builds" "$pairs"
  done
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out"
