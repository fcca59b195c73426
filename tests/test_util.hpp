// What the tests share: scenes read from tests/scenes/*.toml (a free scene built in code
// for the grain-level checks), the settled piles of the real pour, made once per test
// binary build and kept in the build folder, and what the tests read off run results.
#pragma once
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <sstream>
#include <vector>

#include "core/rng.hpp"
#include "core/scene.hpp"
#include "core/scene_reader.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"
#include "run/state_files.hpp"

namespace hopper::test {

inline Scene free_scene(std::vector<GrainInit> grains, std::vector<Segment> walls = {}, double g = 0.0) {
  Scene s = default_scene();
  s.source = "test";
  s.kind = SceneKind::free;
  s.gravity.g_m_s2 = g;
  s.gravity.tilt_deg = 90;  // g* = g
  s.grains_init = std::move(grains);
  s.walls = std::move(walls);
  s.domain = {-0.5, 0.5, -0.5, 0.5};
  s.output.snapshot_interval_s = 0;
  validate_scene(s);
  return s;
}

// One disk of radius r on the plate of a cell tilted at tilt_deg (g* = g sin(tilt) in the
// plane), moving at (vx, vy) and spinning at omega, with plate friction mu (spin: mu_spin,
// -1 = mu): the plate-friction tests of both engines (physics.md §3.1).
inline Scene plate_scene(double tilt_deg, double mu, double vx, double vy, double omega, double mu_spin, double g,
                         double r) {
  Scene s = free_scene({{0, 0, vx, vy, omega, 2 * r}}, {}, g);
  s.gravity.tilt_deg = tilt_deg;
  s.plate.friction = mu;
  s.plate.spin_friction = mu_spin;
  validate_scene(s);
  return s;
}

// tests/scenes/<name>.toml with `overrides` ("section.key=value", as the CLI's --set).
inline Scene read_test_scene(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return read_scene(std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/" + name + ".toml", overrides);
}

// A hopper of about 200 grains: fills, settles and discharges in a few seconds of CPU.
inline Scene small_hopper(const std::vector<std::string>& overrides = {}) {
  return read_test_scene("small_hopper", overrides);
}

// The settled pile of scene `s` poured by `engine` through the real protocol (run_scene
// with fill_only), as a pile file for RunOptions::pile_in or load_pile. ctest runs every
// test in a process of its own, so the pile is kept on disk, one per test binary, named
// by the fill hash (any outlet, [run] or [output] shares it), and remade when the binary
// is newer than it (a rebuilt engine pours another pile). Tests side by side may both
// make it: each writes its own folder and renames the file into place (same contents).
inline std::string pile_for(const Scene& s, const std::string& engine) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const auto built = fs::last_write_time(exe, ec);
  const fs::path dir = fs::path(HOPPER_BUILD_DIR) / "test_piles";
  const fs::path path =
      dir / fmt::format("{}-{}-{}.bin", exe.filename().string(), engine, fill_hash(s, engine).substr(0, 16));
  if (!ec && fs::exists(path) && fs::last_write_time(path) > built) return path.string();
  const fs::path tmp = dir / fmt::format("making-{}-{}", engine, ::getpid());
  fs::create_directories(tmp);
  RunOptions opt;
  opt.out_dir = tmp.string();
  opt.fill_only = true;
  opt.write_snapshots = false;
  const auto sim = make_engine(s, engine, 1);
  run_scene(s, *sim, opt);
  fs::rename(tmp / "pile.bin", path);
  fs::remove_all(tmp);
  return path.string();
}

// Loads the pile of pile_for(s, engine) into `sim` (outlet closed, as the pour left it).
inline FillInfo load_pile_of(const Scene& s, Simulator& sim) {
  Rng rng(s.seed);
  return load_pile(pile_for(s, sim.engine_name()), s, sim, rng, false);
}

// Everything an engine holds, as bytes (bit-identity checks).
inline std::string state_bytes(const Simulator& s) {
  std::ostringstream o;
  s.save_state(o);
  return o.str();
}

// The outlet flow-rate series of a run (m_S/s per measured sample).
inline std::vector<double> flow_series(const RunOutcome& r) {
  const auto m = r.results.measurements.find("outlet_flow");
  return m == r.results.measurements.end() ? std::vector<double>{} : m->second.series.at("flow_rate").values;
}

// The longest stretch of a flow-rate series with no net outflow, in seconds: a clog.
inline double longest_pause_s(const std::vector<double>& flow_rate, double sample_interval_s) {
  std::size_t run = 0, longest = 0;
  for (double q : flow_rate) {
    run = q > 0 ? 0 : run + 1;
    longest = std::max(longest, run);
  }
  return double(longest) * sample_interval_s;
}

inline std::uint64_t total_generation(const Snapshot& s) {
  std::uint64_t n = 0;
  for (auto g : s.generation) n += g;
  return n;
}

}  // namespace hopper::test
