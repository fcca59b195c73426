// Numerical stability at the extremes (issue 4): each case either runs correctly, checked
// against a closed form, or is refused with a message; none writes NaN.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/dem_engine.hpp"
#include "core/material.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
// Head-on collision of two small grains; returns measured e (NaN if the run stopped).
double restitution(Scene s, double v, std::string* error = nullptr) {
  const double d = s.grains.small_diameter_m;
  s.grains_init = {{-0.5 * d - 0.02 * d, 0, 0.5 * v, 0, 0, d}, {0.5 * d + 0.02 * d, 0, -0.5 * v, 0, 0, d}};
  s.time.impact_speed_m_s = v;
  try {
    DemEngine e(s);
    const double t_c = stability(s).contact_time_s;
    e.advance(0.04 * d / v + 4 * t_c);
    const auto& g = e.grains();
    const int a = g.id[0] == 0 ? 0 : 1;
    return (g.vx[1 - a] - g.vx[a]) / v;
  } catch (const SimulationError& err) {
    if (error) *error = err.what();
    return NAN;
  }
}
Scene two_grain_scene() { return test::free_scene({{-2e-3, 0, 0, 0, 0, 2e-3}, {2e-3, 0, 0, 0, 0, 2e-3}}); }
}  // namespace

TEST(Extremes, TimeStepAtHalfOneAndTwiceTheLimit) {
  Scene s = two_grain_scene();
  s.time.impact_speed_m_s = 1.0;
  const double limit = stability(s).dt_limit_s;
  for (double f : {0.5, 1.0}) {
    s.time.dt_s = f * limit;
    ASSERT_TRUE(stability(s).ok) << f;
    EXPECT_NEAR(restitution(s, 1.0), 0.5, 0.02) << "dt = " << f << " x limit";
  }
  s.time.dt_s = 2 * limit;
  const auto st = stability(s);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.message.find("stability limit"), std::string::npos);
  DemEngine e(s);
  EXPECT_THROW(run_scene(s, e, RunOptions{}), SceneError);  // refused unless allow_unstable
  s.time.allow_unstable = true;  // forced past the limit: still a finite, roughly right answer
  const double e2 = restitution(s, 1.0);
  EXPECT_TRUE(std::isfinite(e2));
  EXPECT_NEAR(e2, 0.5, 0.1);
}

TEST(Extremes, RestitutionNearZeroAndOne) {
  Scene s = two_grain_scene();
  s.time.dt_s = 1e-7;
  s.material.restitution = 1e-6;
  const double e0 = restitution(s, 1.0);
  EXPECT_TRUE(std::isfinite(e0));
  EXPECT_LT(e0, 0.01);
  EXPECT_GT(e0, -1e-9);  // they do not pass through each other
  s.material.restitution = 0.0;
  EXPECT_TRUE(std::isfinite(restitution(s, 1.0)));
  s.material.restitution = 1.0;
  EXPECT_NEAR(restitution(s, 1.0), 1.0, 1e-3);
}

TEST(Extremes, StiffAndSoftModuli) {
  for (double E : {1e7, 2e11}) {
    Scene s = two_grain_scene();
    s.material.youngs_modulus_pa = s.material.wall_youngs_modulus_pa = E;
    s.time.impact_speed_m_s = 1.0;
    s.time.dt_s = 0.3 * stability(s).dt_limit_s;
    EXPECT_NEAR(restitution(s, 1.0), 0.5, 0.005) << "E = " << E;
    // A time step fixed for the default modulus is refused for the stiff material.
    Scene fixed = s;
    fixed.time.dt_s = 1e-6;
    EXPECT_EQ(stability(fixed).ok, E < 1e9) << E;
  }
}

TEST(Extremes, FrictionZeroSlidesFrictionTenRolls) {
  const double th = 30 * M_PI / 180, g = 9.81, r = 1e-3;
  for (double mu : {0.0, 10.0}) {
    const Segment wall{0, 0, 0.3 * std::cos(th), -0.3 * std::sin(th)};
    Scene probe = default_scene();
    const double m = disk_mass(probe, r), ks = 4.0 / 3.0 * grain_wall_material(probe).e_star * std::sqrt(r);
    const double d0 = std::pow(m * g * std::cos(th) / ks, 2.0 / 3.0);
    const double px = 0.02 * std::cos(th), py = -0.02 * std::sin(th);
    Scene s = test::free_scene(
        {{px + (r - d0) * std::sin(th), py + (r - d0) * std::cos(th), 0, 0, 0, 2 * r}}, {wall}, g);
    s.material.friction = s.material.wall_friction = mu;
    s.domain = {-0.05, 0.35, -0.35, 0.05};
    DemEngine e(s);
    e.advance(0.005);
    const double v1 = e.grains().vx[0] * std::cos(th) - e.grains().vy[0] * std::sin(th), t1 = e.time();
    e.advance(0.1);
    const double v2 = e.grains().vx[0] * std::cos(th) - e.grains().vy[0] * std::sin(th);
    const double a = (v2 - v1) / (e.time() - t1);
    const double expect = mu == 0 ? g * std::sin(th) : 2.0 / 3.0 * g * std::sin(th);
    EXPECT_NEAR(a, expect, 0.01 * expect) << "mu = " << mu;
    if (mu == 0) {
      EXPECT_EQ(e.grains().omega[0], 0.0);  // mu = 0: rotation is not even modelled
    }
  }
}

TEST(Extremes, GrainAtTenMetresPerSecondIntoABaffle) {
  // A grain shot down onto a hopper baffle at 10 m/s: it rebounds at e x 10 m/s, no tunnelling.
  const Segment baffle{0.0, 0.025, 0.035, 0.025};
  Scene s = test::free_scene({{0.01, 0.030, 0, -10, 0, 2e-3}}, {baffle}, 0.0);
  s.material.restitution = 0.5;
  ASSERT_TRUE(stability(s).ok) << stability(s).message;  // the impact-speed bound includes the 10 m/s
  DemEngine e(s);
  e.advance(0.002);
  const auto& g = e.grains();
  EXPECT_GT(g.y[0], 0.025 + 1e-3);  // above the baffle
  EXPECT_NEAR(g.vy[0], 5.0, 0.05);
  EXPECT_TRUE(std::isfinite(g.x[0] + g.y[0]));
}

TEST(Extremes, SizeRatioOneAndThreeHoppersRun) {
  for (double gamma : {1.0, 3.0}) {
    Scene s = test::small_hopper();
    s.grains.size_ratio = gamma;
    s.hopper.width_m = 0.04;
    s.hopper.outlet_m = 0.02;
    s.hopper.height_m = 0.08;
    s.fill.fill_height_m = 0.05;
    s.run.transient_s = 0.05, s.run.duration_s = 0.1;
    validate_scene(s);
    DemEngine e(s);
    const auto r = run_scene(s, e, RunOptions{});
    EXPECT_GT(r.results.outlet_flow().mean, 0) << gamma;
    for (double q : test::flow_series(r)) EXPECT_TRUE(std::isfinite(q));
    EXPECT_LT(e.max_overlap_fraction(), 0.05) << gamma;
  }
}
