// libFuzzer target: bytes as a DEM state file (the engine part of a pile or checkpoint)
// for a small hopper scene. load_state must accept it or throw std::runtime_error; a state
// it accepts must run a few steps (where only the blow-up check, SimulationError, may stop
// it) and give a snapshot. No crash, no other exception, no sanitizer finding, and no
// allocation beyond the input's size (libFuzzer's -rss_limit_mb / -malloc_limit_mb).
//
// `fuzz_state -write_seeds=DIR` writes a few valid states of the same scene (the corpus seeds).
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/dem_engine.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {

const Scene& scene() {
  static const Scene s = [] {
    Scene t = test::small_hopper();
    t.safety.check_interval_s = 2 * t.time.dt_s;  // blow-up checks within the few steps run
    return t;
  }();
  return s;
}

std::vector<GrainSpec> lattice(int rows, int cols) {
  const Scene& s = scene();
  std::vector<GrainSpec> g;
  const double d = s.grains.small_diameter_m, pitch = 1.25 * s.big_diameter();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const std::uint8_t sp = std::uint8_t((r + c) % 2);
      g.push_back({pitch * (c + 0.7), s.hopper.baffle_height_m + 0.6 * pitch + pitch * r, 0.01 * c, -0.02 * r, 0.5, 0.5 * (sp ? s.big_diameter() : d), sp});
    }
  return g;
}

void write_seed(const std::string& path, const DemEngine& e) {
  std::ofstream o(path, std::ios::binary);
  e.save_state(o);
}

void write_seeds(const std::string& dir) {
  {  // empty
    DemEngine e(scene());
    write_seed(dir + "/empty.bin", e);
  }
  {  // grains added, lists not built yet
    DemEngine e(scene());
    const auto g = lattice(2, 3);
    e.add_grains(g);
    write_seed(dir + "/unbuilt.bin", e);
  }
  {  // settled onto the floor: pairs, wall contacts, springs
    DemEngine e(scene());
    const auto g = lattice(4, 6);
    e.add_grains(g);
    e.advance(0.005);
    write_seed(dir + "/touching.bin", e);
    e.set_outlet_open(true);  // walls change (floor -> baffles), lists stale
    write_seed(dir + "/opened.bin", e);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  for (int k = 1; k < *argc; ++k)
    if (std::strncmp((*argv)[k], "-write_seeds=", 13) == 0) {
      write_seeds((*argv)[k] + 13);
      std::exit(0);
    }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  DemEngine e(scene());
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size), std::ios::binary);
  try {
    e.load_state(in);
  } catch (const std::runtime_error&) {
    return 0;
  }
  try {
    e.advance(4 * scene().time.dt_s);
  } catch (const SimulationError&) {
  }
  Snapshot snap;
  e.snapshot(snap);
  (void)e.kinetic_energy(), (void)e.max_grain_top(), (void)e.max_overlap_fraction();
  return 0;
}
