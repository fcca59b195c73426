// Golden data: the small hopper with seed 1 must reproduce the committed flow-rate series
// and final state bit for bit (this build, any thread count). Regenerate after an
// intended change of the physics with:  HOPPER_REGEN_GOLDEN=1 build/tests/test_regression --gtest_filter=Golden*
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/dem_engine.hpp"
#include "io/atomic_file.hpp"
#include "io/sha256.hpp"
#include "protocol/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
std::string snapshot_digest(const Snapshot& s) {
  std::string bytes;
  auto add = [&](const auto& v) {
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
  };
  add(s.x), add(s.y), add(s.vx), add(s.vy), add(s.omega), add(s.generation);
  return sha256_hex(bytes);
}
}  // namespace

TEST(Golden, SmallHopperSeedOne) {
  Scene s = test::small_hopper();
  s.run.transient_s = 0.05, s.run.duration_s = 0.1;
  DemEngine e(s, 1);
  const RunOutcome r = run_scene(s, e, RunOptions{});
  nlohmann::json now = {{"scene", "tests/scenes/small_hopper.toml, transient 0.05 s, duration 0.1 s, seed 1"},
                        {"grains", r.results.grains},
                        {"bulk_packing", r.results.bulk_packing()},
                        {"flow_rate_mS_per_s", test::flow_series(r)},
                        {"final_state_sha256", snapshot_digest(r.final_state)}};
  const std::string path = std::string(HOPPER_SOURCE_DIR) + "/data/golden/small_hopper.json";
  if (std::getenv("HOPPER_REGEN_GOLDEN")) {
    write_atomic_text(path, now.dump(1) + "\n");
    GTEST_SKIP() << "regenerated " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing " << path << " (regenerate with HOPPER_REGEN_GOLDEN=1)";
  const auto gold = nlohmann::json::parse(in);
  EXPECT_EQ(now["grains"], gold["grains"]);
  EXPECT_EQ(now["flow_rate_mS_per_s"], gold["flow_rate_mS_per_s"]);
  EXPECT_EQ(now["bulk_packing"].get<double>(), gold["bulk_packing"].get<double>());
  EXPECT_EQ(now["final_state_sha256"], gold["final_state_sha256"]);
}
