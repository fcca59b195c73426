// Google Benchmark kernels of the DEM engine on a dense pile of the paper's scene
// (data/scenes/paper.toml, or $HOPPER_BENCH_SCENE), built geometrically by
// dense_pile.hpp and settled for a few hundred steps: no pour is needed.
// items_per_second is grains processed per second; for the step cases that is
// particle-steps/s. Wall-clock time is used throughout (OpenMP threads).
//   build/bench/bench_kernels [--benchmark_filter=Step] [--benchmark_format=json]
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <memory>

#include "dense_pile.hpp"
#include "core/scene_reader.hpp"
#include "measure/outlet_flow.hpp"
#include "measure/packing.hpp"

using namespace hopper;

namespace {

constexpr int kSettleSteps = 500;  // lets the construction's contacts load under gravity

const Scene& scene() {
  static const Scene s = [] {
    const char* env = std::getenv("HOPPER_BENCH_SCENE");
    return read_scene(env ? env : HOPPER_SOURCE_DIR "/data/scenes/paper.toml");
  }();
  return s;
}

const bench::DensePile& pile() {
  static const bench::DensePile p = bench::build_dense_pile(scene());
  return p;
}

// One engine per (threads, outlet) pair, kept across cases. Closed: a static pile, as
// settled; open: the same pile discharging.
DemEngine& engine(int threads, bool open) {
  static std::map<std::pair<int, bool>, std::unique_ptr<DemEngine>> cache;
  auto& e = cache[{threads, open}];
  if (!e) {
    e = bench::make_dense_engine(scene(), pile(), threads, false);
    e->advance(kSettleSteps * scene().time.dt_s);
    if (open) e->set_outlet_open(true), e->rebuild_lists(false);
  }
  return *e;
}

void counters(benchmark::State& st, const DemEngine& e) {
  std::size_t contacts = 0;
  const auto& p = e.pairs();
  for (std::size_t k = 0; k < p.size(); ++k) contacts += p.fx[k] != 0.0 || p.fy[k] != 0.0;
  st.counters["grains"] = double(e.grain_count());
  st.counters["pairs"] = double(p.size());
  st.counters["contacts"] = double(contacts);
  st.SetItemsProcessed(std::int64_t(st.iterations()) * std::int64_t(e.grain_count()));
}

// Pair forces (Hertz-Mindlin on every listed pair) + per-grain gather with wall contacts
// and gravity: one force evaluation, as in a step, without the integrator.
void BM_ForcePass(benchmark::State& st) {
  DemEngine& e = engine(int(st.range(0)), false);
  for (auto _ : st) {
    e.compute_forces();
    benchmark::ClobberMemory();
  }
  counters(st, e);
}
BENCHMARK(BM_ForcePass)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

// Cell binning, pair search, spring carry-over, transposed index, wall candidates
// (serial in the engine, so one thread); sort=1 adds the spatial reordering.
void BM_NeighborBuild(benchmark::State& st) {
  DemEngine& e = engine(1, false);
  const bool sort = st.range(0) != 0;
  for (auto _ : st) {
    e.rebuild_lists(sort);
    benchmark::ClobberMemory();
  }
  counters(st, e);
}
BENCHMARK(BM_NeighborBuild)->ArgName("sort")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMicrosecond);

// A full velocity-Verlet step (drift, list check/rebuild, forces, kick, recycling and
// sanity checks at their intervals): items_per_second = particle-steps/s.
void BM_Step(benchmark::State& st) {
  DemEngine& e = engine(int(st.range(0)), st.range(1) != 0);
  const auto builds0 = e.stats().list_builds;
  for (auto _ : st) e.step_once();
  counters(st, e);
  st.counters["list_builds"] = double(e.stats().list_builds - builds0);  // rebuilds during the timed steps
}
BENCHMARK(BM_Step)
    ->ArgNames({"threads", "open"})
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// Measurements, on snapshots of the settled pile.
void BM_Snapshot(benchmark::State& st) {
  const DemEngine& e = engine(1, false);
  Snapshot s;
  for (auto _ : st) {
    e.snapshot(s);
    benchmark::DoNotOptimize(s.x.data());
  }
  st.SetItemsProcessed(std::int64_t(st.iterations()) * std::int64_t(e.grain_count()));
}
BENCHMARK(BM_Snapshot)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_PackingFraction(benchmark::State& st) {
  const DemEngine& e = engine(1, false);
  Snapshot s;
  e.snapshot(s);
  const Scene& sc = scene();
  const Rect bulk = bulk_region(s, sc.hopper.width_m, sc.hopper.baffle_height_m, 5 * sc.max_diameter());
  double phi = 0;
  for (auto _ : st) benchmark::DoNotOptimize(phi = packing_fraction(s, bulk));
  st.counters["phi"] = phi;
  st.SetItemsProcessed(std::int64_t(st.iterations()) * std::int64_t(s.size()));
}
BENCHMARK(BM_PackingFraction)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_OutletFlow(benchmark::State& st) {
  const DemEngine& e = engine(1, true);
  Snapshot a, b;
  e.snapshot(a);
  b = a;
  for (std::size_t k = 0; k < b.size(); k += 7) b.y[k] -= 1.0;  // some grains cross y = Hb
  OutletFlowCounter c(scene().hopper.baffle_height_m);
  c.update(a);
  bool flip = false;
  double mass = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(mass = c.update(flip ? a : b));
    flip = !flip;
  }
  st.SetItemsProcessed(std::int64_t(st.iterations()) * std::int64_t(a.size()));
}
BENCHMARK(BM_OutletFlow)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
