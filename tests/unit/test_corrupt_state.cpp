// Corrupt state files (piles, checkpoints) are refused with std::runtime_error, never a
// crash or an unbounded allocation: truncation at every section boundary and at random
// offsets, random byte flips, and targeted corruptions (NaN position, id out of range,
// huge claimed lengths, list indices out of range, overlapping grains). Both engines.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "box2d_baseline/box2d_engine.hpp"
#include "core/rng.hpp"
#include "engine/dem_engine.hpp"
#include "engine/dem_state_check.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {

// A 40 mm x 120 mm hopper (data/scenes/default.toml's size) with ~300 grains on a jittered
// lattice, dropped for 10 ms: grains touch each other and the floor, so the pair and wall
// lists and the springs are all non-empty.
Scene corrupt_test_scene() {
  Scene s = default_scene();
  s.source = "corrupt_test";
  s.hopper.width_m = 0.04, s.hopper.height_m = 0.12, s.hopper.baffle_height_m = 0.01, s.hopper.outlet_m = 0.014;
  s.fill.fill_height_m = 0.1;
  s.output.snapshot_interval_s = 0;
  validate_scene(s);
  return s;
}

std::vector<GrainSpec> lattice(const Scene& s) {
  Rng rng(7);
  std::vector<GrainSpec> g;
  const double d = s.grains.small_diameter_m, pitch = 1.25 * d;
  for (int row = 0; row < 20; ++row)
    for (int col = 0; col < 15; ++col) {
      const std::uint8_t sp = std::uint8_t((row + col) % 2);
      const double r = 0.5 * (sp ? s.big_diameter() : d);
      g.push_back({pitch * (col + 0.6) + rng.uniform(-0.05, 0.05) * d, s.hopper.baffle_height_m + 0.5 * pitch + pitch * row, rng.uniform(-0.05, 0.05),
                   rng.uniform(-0.05, 0.05), 0, r, sp});
    }
  return g;
}

template <class Engine>
std::string saved(const Engine& e) {
  std::ostringstream o(std::ios::binary);
  e.save_state(o);
  return o.str();
}

const Scene& scene() {
  static const Scene s = corrupt_test_scene();
  return s;
}

const std::string& dem_state() {
  static const std::string bytes = [] {
    DemEngine e(scene());
    const auto g = lattice(scene());
    e.add_grains(g);
    e.advance(0.01);
    return saved(e);
  }();
  return bytes;
}

const std::string& box2d_state() {
  static const std::string bytes = [] {
    Box2dEngine e(scene());
    const auto g = lattice(scene());
    e.add_grains(g);
    e.advance(0.01);
    return saved(e);
  }();
  return bytes;
}

enum class Load { ok, refused };

// Loads into a fresh engine. A refused file must throw std::runtime_error (anything else
// escapes and fails the test). A file that loads must also run: a few steps, where only
// the engine's blow-up check (SimulationError) may stop it.
template <class Engine>
Load try_load(const std::string& bytes, std::string* message = nullptr) {
  Engine e(scene());
  std::istringstream in(bytes, std::ios::binary);
  try {
    e.load_state(in);
  } catch (const std::runtime_error& err) {
    if (message) *message = err.what();
    return Load::refused;
  }
  try {
    e.advance(5 * scene().time.dt_s);
    Snapshot snap;
    e.snapshot(snap);
  } catch (const SimulationError&) {
  }
  return Load::ok;
}

// Where each section of a DEM state file starts (its length field), in file order.
struct Section {
  std::string name;
  std::size_t at;        // offset of the 8-byte length (or of the value, for scalars)
  std::size_t data;      // offset of the first element
  std::size_t elem = 0;  // element size, bytes (0: a scalar block)
  std::uint64_t count = 0;
};

std::uint64_t u64_at(const std::string& b, std::size_t at) {
  std::uint64_t v;
  std::memcpy(&v, b.data() + at, 8);
  return v;
}
template <class T>
void put_at(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}

std::vector<Section> dem_sections(const std::string& b) {
  static const std::vector<std::pair<std::string, std::size_t>> layout = {
      {"x", 8}, {"y", 8}, {"vx", 8}, {"vy", 8}, {"omega", 8}, {"fx", 8}, {"fy", 8}, {"torque", 8},
      {"radius", 8}, {"inv_mass", 8}, {"inv_inertia", 8}, {"x_built", 8}, {"y_built", 8}, {"id", 4},
      {"generation", 4}, {"species", 1}, {"active", 1}, {"fresh", 1}, {"pair_i", 4}, {"pair_j", 4},
      {"gather_start", 4}, {"gather_entry", 4}, {"pair_xi", 8}, {"pair_fx", 8}, {"pair_fy", 8}, {"pair_ft", 8},
      {"wall_start", 4}, {"wall", 4}, {"wall_xi", 8}, {"wall_fx", 8}, {"wall_fy", 8}, {"queue", 4}};
  std::vector<Section> out;
  std::size_t at = std::strlen("HOPPER-DEM-STATE-1");
  out.push_back({"grain_count", at, at});
  at += 8;
  for (const auto& [name, elem] : layout) {
    const std::uint64_t n = u64_at(b, at);
    out.push_back({name, at, at + 8, elem, n});
    at += 8 + n * elem;
  }
  out.push_back({"counters", at, at});
  return out;
}

Section section(const std::vector<Section>& s, const std::string& name) {
  for (const auto& x : s)
    if (x.name == name) return x;
  throw std::logic_error("no section " + name);
}

}  // namespace

TEST(CorruptState, TheUncorruptedStatesLoadAndContinue) {
  const auto secs = dem_sections(dem_state());
  EXPECT_EQ(section(secs, "x").count, 300u);
  EXPECT_GT(section(secs, "pair_i").count, 100u);  // touching and near grains are listed
  EXPECT_GT(section(secs, "wall").count, 10u);     // the bottom row is on the floor
  EXPECT_EQ(try_load<DemEngine>(dem_state()), Load::ok);
  EXPECT_EQ(try_load<Box2dEngine>(box2d_state()), Load::ok);
}

TEST(CorruptState, DemTruncationAtEverySectionBoundaryIsRefused) {
  const std::string& b = dem_state();
  for (const auto& s : dem_sections(b))
    for (std::size_t cut : {s.at, s.at + 1, s.data, s.data + 1, s.data + s.count * s.elem / 2}) {
      if (cut < b.size()) {
        EXPECT_EQ(try_load<DemEngine>(b.substr(0, cut)), Load::refused) << "cut at " << cut << " in " << s.name;
      }
    }
  Rng rng(11);
  for (int k = 0; k < 200; ++k) {
    const std::size_t cut = std::size_t(rng.uniform(0.0, double(b.size())));
    EXPECT_EQ(try_load<DemEngine>(b.substr(0, cut)), Load::refused) << "cut at " << cut;
  }
  std::string msg;
  try_load<DemEngine>(b.substr(0, section(dem_sections(b), "pair_xi").data + 3), &msg);
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(CorruptState, DemRandomByteFlipsAreRefusedOrLoadCleanly) {
  const std::string& good = dem_state();
  Rng rng(12);
  int refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string b = good;
    const int flips = 1 + trial % 3;
    for (int f = 0; f < flips; ++f) {
      const std::size_t at = std::size_t(rng.uniform(0.0, double(b.size())));
      b[at] = char(b[at] ^ char(1 + int(rng.uniform(0.0, 255.0))));
    }
    refused += try_load<DemEngine>(b) == Load::refused;
  }
  // Most bytes are doubles' low mantissa bits (harmless); lengths, ids and flags are not.
  EXPECT_GT(refused, 20);
  EXPECT_LT(refused, 400);
}

TEST(CorruptState, DemNanPositionIsRefused) {
  std::string b = dem_state();
  const auto& x = section(dem_sections(b), "x");
  put_at(b, x.data + 8 * 17, std::numeric_limits<double>::quiet_NaN());
  std::string msg;
  EXPECT_EQ(try_load<DemEngine>(b, &msg), Load::refused);
  EXPECT_NE(msg.find("x[17] is not finite"), std::string::npos) << msg;
  b = dem_state();
  put_at(b, section(dem_sections(b), "vy").data + 8 * 3, std::numeric_limits<double>::infinity());
  EXPECT_EQ(try_load<DemEngine>(b), Load::refused);
}

TEST(CorruptState, DemIdOutOfRangeOrRepeatedIsRefused) {
  std::string b = dem_state();
  const auto& id = section(dem_sections(b), "id");
  put_at(b, id.data + 4 * 5, std::uint32_t(1'000'000));
  std::string msg;
  EXPECT_EQ(try_load<DemEngine>(b, &msg), Load::refused);
  EXPECT_NE(msg.find("grain id 1000000 at index 5 is out of range"), std::string::npos) << msg;
  b = dem_state();
  std::uint32_t first;
  std::memcpy(&first, b.data() + id.data, 4);
  put_at(b, id.data + 4 * 9, first);
  EXPECT_EQ(try_load<DemEngine>(b, &msg), Load::refused);
  EXPECT_NE(msg.find("appears twice"), std::string::npos) << msg;
}

TEST(CorruptState, DemHugeClaimedLengthIsRefusedWithoutAllocating) {
  for (const char* name : {"x", "id", "species", "pair_i", "gather_entry", "wall_xi", "queue"}) {
    for (std::uint64_t claim : {std::uint64_t(1) << 60, std::uint64_t(1) << 40, std::uint64_t(1) << 28}) {
      std::string b = dem_state();
      put_at(b, section(dem_sections(b), name).at, claim);
      const auto t0 = std::chrono::steady_clock::now();
      std::string msg;
      EXPECT_EQ(try_load<DemEngine>(b, &msg), Load::refused) << name;
      // 2^28 doubles would be 2 GiB: refused from the length alone, before any resize.
      EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5) << name;
      EXPECT_NE(msg.find("truncated"), std::string::npos) << name << ": " << msg;
      EXPECT_NE(msg.find("bytes are left"), std::string::npos) << name << ": " << msg;
    }
  }
}

TEST(CorruptState, DemListIndicesOutOfRangeAreRefused) {
  const std::string& good = dem_state();
  struct Case {
    const char* section;
    std::size_t index;
    std::uint32_t value;
    const char* message;
  } cases[] = {{"pair_j", 0, 300, "pair 0"},
               {"pair_i", 2, 299, "pair 2"},
               {"gather_start", 7, 0xfffffff0u, "gather_start decreases"},
               {"gather_entry", 4, 0xfffffff0u, "does not name a pair"},
               {"wall_start", 300, 0, "wall start"},
               {"wall", 0, 77, "names wall 77"}};
  for (const auto& c : cases) {
    std::string b = good;
    put_at(b, section(dem_sections(b), c.section).data + 4 * c.index, c.value);
    std::string msg;
    EXPECT_EQ(try_load<DemEngine>(b, &msg), Load::refused) << c.section;
    EXPECT_NE(msg.find(c.message), std::string::npos) << c.section << ": " << msg;
  }
}

TEST(CorruptState, DemGrainPropertiesOutsideTheSceneAreRefused) {
  const std::string& good = dem_state();
  auto refuse = [&](const char* name, std::size_t byte_offset, auto value, const char* message) {
    std::string b = good;
    put_at(b, section(dem_sections(b), name).data + byte_offset, value);
    std::string msg;
    EXPECT_EQ(try_load<DemEngine>(b, &msg), Load::refused) << name;
    EXPECT_NE(msg.find(message), std::string::npos) << name << ": " << msg;
  };
  refuse("radius", 8 * 4, -1e-3, "radius");
  refuse("radius", 8 * 4, 0.0, "radius");
  refuse("radius", 8 * 4, 5e-3, "radius");  // a 10 mm grain in a scene of 2 and 2.4 mm grains
  refuse("radius", 8 * 4, 1.1e-3, "inverse mass");  // in range, but its mass is of another radius
  refuse("inv_mass", 8 * 4, 1.0, "inverse mass");
  refuse("inv_inertia", 8 * 4, 1.0, "inverse mass or inertia");
  refuse("species", 3, std::uint8_t(2), "species[3]");
  refuse("active", 3, std::uint8_t(7), "active[3]");
  {  // inactive and not queued: a grain removed for good (RemoveMode::leave), a valid state
    std::string b = good;
    put_at(b, section(dem_sections(b), "active").data + 3, std::uint8_t(0));
    EXPECT_EQ(try_load<DemEngine>(b), Load::ok);
  }
  refuse("fresh", 3, std::uint8_t(255), "fresh[3]");
}

TEST(CorruptState, DemOverlappingGrainsAreRefused) {
  std::string b = dem_state();
  const auto secs = dem_sections(b);
  // Grain 10 onto grain 11 (1 mm apart: half a small radius... far above the limit).
  double x11, y11;
  std::memcpy(&x11, b.data() + section(secs, "x").data + 8 * 11, 8);
  std::memcpy(&y11, b.data() + section(secs, "y").data + 8 * 11, 8);
  put_at(b, section(secs, "x").data + 8 * 10, x11 + 0.5e-3);
  put_at(b, section(secs, "y").data + 8 * 10, y11);
  std::string msg;
  EXPECT_EQ(try_load<DemEngine>(b, &msg), Load::refused);
  EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
}

TEST(CorruptState, OverlapSweepEqualsBruteForceAndIsFast) {
  // A dense random pile of ~9000 grains (the size of a real pile): the sweep finds the
  // brute-force maximum, well inside the 0.3 s the check may take.
  Rng rng(5);
  GrainState g;
  const std::size_t n = 9000;
  for (std::size_t k = 0; k < n; ++k) {
    g.x.push_back(rng.uniform(0.0, 0.2)), g.y.push_back(rng.uniform(0.0, 0.17));
    g.radius.push_back(rng.uniform(1e-3, 1.2e-3)), g.active.push_back(k % 50 != 0);
  }
  double brute = 0;
  for (std::size_t a = 0; a < 1500; ++a)
    for (std::size_t b = a + 1; b < 1500; ++b) {
      if (!g.active[a] || !g.active[b]) continue;
      const double d = std::hypot(g.x[a] - g.x[b], g.y[a] - g.y[b]), rs = g.radius[a] + g.radius[b];
      if (d < rs) brute = std::max(brute, (rs - d) / std::min(g.radius[a], g.radius[b]));
    }
  GrainState head;
  head.x.assign(g.x.begin(), g.x.begin() + 1500), head.y.assign(g.y.begin(), g.y.begin() + 1500);
  head.radius.assign(g.radius.begin(), g.radius.begin() + 1500), head.active.assign(g.active.begin(), g.active.begin() + 1500);
  EXPECT_GT(brute, 0.5);
  EXPECT_DOUBLE_EQ(max_active_overlap_fraction(head), brute);
  const auto t0 = std::chrono::steady_clock::now();
  const double ov = max_active_overlap_fraction(g);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(ov, brute);
  EXPECT_LT(secs, 0.3);
  RecordProperty("sweep_9000_s", std::to_string(secs));
}

// Box2D: header (magic 8, version 4, scale, dt, step, time 8 each, outlet 1, recycled 8,
// v0 8, count 8), then 90-byte grain records, then the recycling queue.
namespace {
constexpr std::size_t kB2Header = 8 + 4 + 8 * 4 + 1 + 8 + 8 + 8, kB2Record = 90;
}

TEST(CorruptState, Box2dTruncationAndFlipsAreRefusedOrLoadCleanly) {
  const std::string& good = box2d_state();
  ASSERT_EQ(u64_at(good, kB2Header - 8), 300u);
  ASSERT_EQ(good.size(), kB2Header + 300 * kB2Record + 8);
  for (std::size_t cut : {std::size_t(0), std::size_t(8), std::size_t(12), kB2Header - 8, kB2Header - 1, kB2Header,
                          kB2Header + 1, kB2Header + 150 * kB2Record + 17, good.size() - 8, good.size() - 1})
    EXPECT_EQ(try_load<Box2dEngine>(good.substr(0, cut)), Load::refused) << "cut at " << cut;
  Rng rng(21);
  for (int k = 0; k < 100; ++k) {
    const std::size_t cut = std::size_t(rng.uniform(0.0, double(good.size())));
    EXPECT_EQ(try_load<Box2dEngine>(good.substr(0, cut)), Load::refused) << "cut at " << cut;
  }
  int refused = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::string b = good;
    const std::size_t at = std::size_t(rng.uniform(0.0, double(b.size())));
    b[at] = char(b[at] ^ char(1 + int(rng.uniform(0.0, 255.0))));
    refused += try_load<Box2dEngine>(b) == Load::refused;
  }
  EXPECT_GT(refused, 10);
}

TEST(CorruptState, Box2dTargetedCorruptionsAreRefused) {
  const std::string& good = box2d_state();
  auto refuse = [&](std::size_t at, auto value, const char* message) {
    std::string b = good;
    put_at(b, at, value);
    std::string msg;
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(try_load<Box2dEngine>(b, &msg), Load::refused) << message;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5) << message;
    EXPECT_NE(msg.find(message), std::string::npos) << msg;
  };
  const std::size_t g5 = kB2Header + 5 * kB2Record;  // record: id 4, gen 4, species 1, active 1, r 8, m 8, floats, doubles
  refuse(kB2Header - 8, std::uint64_t(1) << 31, "bytes are left");  // 2^31 records claimed: no 200 GB allocation
  refuse(kB2Header - 8, std::uint64_t(301), "bytes are left");
  refuse(g5, std::uint32_t(1'000'000), "ids out of order");
  refuse(g5 + 10, -1.0, "radius");
  refuse(g5 + 18, 1.0, "mass");
  refuse(g5 + 8, std::uint8_t(2), "species");
  refuse(g5 + 26, std::numeric_limits<float>::quiet_NaN(), "non-finite position");
  refuse(g5 + 50, std::numeric_limits<double>::infinity(), "re-entry target");
  {  // inactive and not queued: a grain removed for good (RemoveMode::leave), a valid state
    std::string b = good;
    put_at(b, g5 + 9, std::uint8_t(0));
    EXPECT_EQ(try_load<Box2dEngine>(b), Load::ok);
  }
  refuse(good.size() - 8, std::uint64_t(1) << 58, "bytes are left");
  // Grain 5 onto grain 6.
  std::string b = good;
  float x6, y6;
  std::memcpy(&x6, b.data() + g5 + kB2Record + 26, 4);
  std::memcpy(&y6, b.data() + g5 + kB2Record + 30, 4);
  put_at(b, g5 + 26, x6 + float(0.5e-3 * scene().box2d.length_scale));
  put_at(b, g5 + 30, y6);
  std::string msg;
  EXPECT_EQ(try_load<Box2dEngine>(b, &msg), Load::refused);
  EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
}
