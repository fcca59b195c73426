#!/usr/bin/env bash
# What one OpenMP parallel region (fork + static loop + barrier) costs with 2 threads,
# under each wait policy: the fixed price that DemEngine pays three times a step when it
# uses more than one thread (bench/REPORT.md, "Threads"). A busy machine inflates the mean;
# the minimum over many short samples is the quiet-machine cost.
#   bench/omp_region_cost.sh        (builds /tmp/omp_region_cost with g++ -O2 -fopenmp)
set -euo pipefail
src=$(mktemp --suffix=.cpp)
trap 'rm -f "$src"' EXIT
cat >"$src" <<'CPP'
#include <omp.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
int main() {
  static double a[64];
  double best = 1e9, sum = 0;
  const int samples = 2000, per = 50;
  for (int s = 0; s < samples; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < per; ++r) {
#pragma omp parallel for num_threads(2) schedule(static)
      for (int k = 0; k < 64; ++k) a[k] += 1.0;
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / per;
    best = std::min(best, us), sum += us;
  }
  std::printf("2-thread region: min %.2f us, mean %.2f us\n", best, sum / samples);
}
CPP
g++ -O2 -fopenmp "$src" -o /tmp/omp_region_cost
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
for policy in "OMP_WAIT_POLICY=passive" "GOMP_SPINCOUNT=300000 (libgomp default)" "OMP_WAIT_POLICY=active"; do
  printf '%-40s ' "$policy"
  env ${policy%% *} /tmp/omp_region_cost
done
