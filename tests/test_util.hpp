// Scenes built in code for the tests: a free scene (explicit grains and walls, no
// gravity unless asked) and a small hopper.
#pragma once
#include <vector>

#include "core/scene.hpp"
#include "core/scene_reader.hpp"
#include "protocol/run.hpp"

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

// A hopper of about 150 grains: fills, settles and discharges in a few seconds of CPU.
inline Scene small_hopper() {
  Scene s = default_scene();
  s.source = "small_hopper";
  s.hopper.width_m = 0.024;
  s.hopper.height_m = 0.06;
  s.hopper.baffle_height_m = 0.008;
  s.hopper.outlet_m = 0.012;
  s.fill.fill_height_m = 0.045;
  s.run.transient_s = 0.1;
  s.run.duration_s = 0.3;
  s.run.sample_interval_s = 0.01;
  s.run.block_count = 6;
  s.output.snapshot_interval_s = 0;
  validate_scene(s);
  return s;
}

// The outlet flow-rate series of a run (m_S/s per measured sample).
inline std::vector<double> flow_series(const RunOutcome& r) {
  const auto m = r.results.measurements.find("outlet_flow");
  return m == r.results.measurements.end() ? std::vector<double>{} : m->second.series.at("flow_rate").values;
}

}  // namespace hopper::test
