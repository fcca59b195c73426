// The sweep merge's Beverloo groups: runs that differ only in D (and the seed) make one
// fit; another hopper width, or another measurement setting, makes another group. Flow
// rates drawn from Q = C sqrt(g) (D - k d)^1.5 give back the k they were made with.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "study/sweep_table.hpp"

using namespace hopper;

namespace {
SweepRun run(const std::string& name, double outlet_mm, double width_mm, double q, int seed = 1) {
  SweepRun r;
  r.row.name = name;
  r.row.overrides = {"hopper.outlet_mm=" + std::to_string(outlet_mm), "hopper.width_mm=" + std::to_string(width_mm),
                     "scene.seed=" + std::to_string(seed)};
  r.ok = true;
  auto& e = r.results.measurements["outlet_flow"].estimates["flow_rate"];
  e.mean = q, e.stderr_ = 0.01 * q, e.unit = "m_S/s", e.blocks = 10, e.steady = true;
  return r;
}
}  // namespace

TEST(SweepTable, BeverlooGroupsDifferOnlyInTheOutlet) {
  const auto dir = std::filesystem::temp_directory_path() / "hopper_test_sweep_table";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SweepFile f;
  f.path = (dir / "sweep.toml").string();
  f.scene_path = std::string(HOPPER_SOURCE_DIR) + "/tests/scenes/small_hopper.toml";
  f.base = {"grains.big_mass_fraction=0"};
  const double k = 1.5, d = 2e-3, c = 3e5, g = 9.81;
  auto law = [&](double outlet_mm) { return c * std::sqrt(g) * std::pow(outlet_mm * 1e-3 - k * d, 1.5); };
  std::vector<SweepRun> runs;
  for (double D : {8.0, 10.0, 12.0, 14.0}) {
    runs.push_back(run("w24_d" + std::to_string(int(D)), D, 24, law(D), int(D) % 2 + 1));  // two seeds: pooled
    runs.push_back(run("w30_d" + std::to_string(int(D)), D, 30, 1.1 * law(D)));              // another width
  }
  merge_sweep(f, dir.string(), runs);
  std::ifstream in(dir / "beverloo.json");
  const auto fits = nlohmann::json::parse(in)["fits"];
  ASSERT_EQ(fits.size(), 2u) << fits.dump(1);  // one curve per width, not one of eight points
  for (const auto& fit : fits) {
    EXPECT_EQ(fit["points"], 4);
    EXPECT_NEAR(fit["k"].get<double>(), k, 1e-6);  // Q x 1.1 changes C, not k
  }
}
