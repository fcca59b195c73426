// Scene files: defaults, units, and errors that name the file, the key and the limit.
#include <gtest/gtest.h>

#include "core/scene_params.hpp"
#include "core/scene_reader.hpp"

using namespace hopper;

namespace {
std::string error_of(const std::string& toml, const std::vector<std::string>& ov = {}) {
  try {
    parse_scene(toml, "x.toml", ov);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SceneReader, EmptyFileGivesTheDefaultsTable) {
  const Scene s = parse_scene("", "empty.toml");
  for (const auto& p : scene_params()) EXPECT_DOUBLE_EQ(param_value(p, s), p.def) << p.section << "." << p.key;
  EXPECT_DOUBLE_EQ(s.hopper.width_m, 0.1);  // SPEC defaults, in SI
  EXPECT_DOUBLE_EQ(s.time.dt_s, 1e-6);
  EXPECT_NEAR(s.gravity.effective(), 3.0315, 1e-4);
  for (const auto& p : scene_params()) EXPECT_TRUE(p.def >= p.lo && p.def <= p.hi) << p.key;
}

TEST(SceneReader, UnitsAreConvertedByKey) {
  const Scene s = parse_scene("[hopper]\noutlet_mm = 20\n[time]\ndt_s = 5e-7\n", "x.toml");
  EXPECT_DOUBLE_EQ(s.hopper.outlet_m, 0.02);
  EXPECT_DOUBLE_EQ(s.time.dt_s, 5e-7);
}

TEST(SceneReader, ErrorsNameFileKeyAndLimit) {
  EXPECT_NE(error_of("[hopper]\nwidht_mm = 3\n").find("x.toml: hopper.widht_mm: unknown key"), std::string::npos);
  EXPECT_NE(error_of("[hopperz]\nwidth_mm = 3\n").find("hopperz: unknown table"), std::string::npos);
  EXPECT_NE(error_of("[hopper]\nwidth_mm = \"wide\"\n").find("hopper.width_mm: expected a number"), std::string::npos);
  const auto range = error_of("[material]\npoisson_ratio = 0.7\n");
  EXPECT_NE(range.find("material.poisson_ratio: 0.7 is out of range: allowed range [0, 0.49]"), std::string::npos)
      << range;
  EXPECT_NE(error_of("[contact]\ntangential_stiffness = \"hooke\"\n").find("one of mindlin|paper"), std::string::npos);
  EXPECT_NE(error_of("[hopper]\nwidth_mm = 50\noutlet_mm = 60\n").find("hopper.outlet_mm: 60 must be smaller"),
            std::string::npos);
  EXPECT_NE(error_of("[fill]\nfill_height_mm = 449\n").find("fill.fill_height_mm"), std::string::npos);
  EXPECT_NE(error_of("[hopper\n").find("TOML parse error"), std::string::npos);
  EXPECT_NE(error_of("[scene]\nkind = \"free\"\n").find("needs at least one [[grain]]"), std::string::npos);
  EXPECT_NE(error_of("", {"hopper.outlet_mm=-1"}).find("--set: hopper.outlet_mm"), std::string::npos);
  EXPECT_NE(error_of("[scene]\nkind = \"free\"\n[[grain]]\nx_mm = 0\ny_mm = 0\ndiameter_mm = 2\n[[grain]]\nx_mm = "
                     "0.5\ny_mm = 0\ndiameter_mm = 2\n")
                .find("overlaps grain[0]"),
            std::string::npos);
}

TEST(SceneReader, OverridesAndCanonicalRoundTrip) {
  const Scene s = parse_scene("[grains]\nbig_mass_fraction = 0.2\n", "x.toml",
                              {"hopper.outlet_mm=20", "contact.tangential_stiffness=paper"});
  EXPECT_DOUBLE_EQ(s.hopper.outlet_m, 0.02);
  EXPECT_EQ(s.contact.tangential_stiffness, TangentialStiffness::paper);
  const Scene r = parse_scene(canonical_toml(s), "canon.toml");
  EXPECT_EQ(canonical_toml(r), canonical_toml(s));
}

TEST(SceneReader, ShippedScenesAreValid) {
  for (const char* f : {"data/scenes/default.toml", "data/scenes/paper.toml"}) {
    EXPECT_NO_THROW(read_scene(std::string(HOPPER_SOURCE_DIR) + "/" + f)) << f;
  }
}
