// The contact law term by term against physics.md §3.
#include <gtest/gtest.h>

#include <cmath>

#include "core/contact_law.hpp"
#include "core/material.hpp"
#include "core/rng.hpp"
#include "core/scene.hpp"

using namespace hopper;

namespace {
PairMaterial mat(double e = 0.5, double mu = 0.5, TangentialStiffness ts = TangentialStiffness::mindlin) {
  Scene s = default_scene();
  s.material.restitution = e;
  s.material.friction = mu;
  s.contact.tangential_stiffness = ts;
  return grain_grain_material(s);
}
}  // namespace

TEST(ContactLaw, EffectiveModuliFollowTheInverseSums) {
  const PairMaterial m = mat();
  const double E = 1e9, nu = 0.3;
  EXPECT_NEAR(m.e_star, 1.0 / (2 * (1 - nu * nu) / E), 1e-6 * m.e_star);  // not the paper's printed E*
  EXPECT_NEAR(m.g_star, 1.0 / (2 * 2 * (2 - nu) * (1 + nu) / E), 1e-6 * m.g_star);
  EXPECT_DOUBLE_EQ(m.st_modulus, 8 * m.g_star);
  EXPECT_DOUBLE_EQ(mat(0.5, 0.5, TangentialStiffness::paper).st_modulus, 8 * m.e_star);
}

TEST(ContactLaw, BetaLimits) {
  EXPECT_DOUBLE_EQ(beta_of_restitution(1.0), 0.0);
  EXPECT_DOUBLE_EQ(beta_of_restitution(0.0), -1.0);
  EXPECT_NEAR(beta_of_restitution(0.5), std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + M_PI * M_PI), 1e-15);
  EXPECT_LT(beta_of_restitution(1e-9), -0.98);
}

TEST(ContactLaw, NormalForceIsHertzPlusDamping) {
  const PairMaterial m = mat(0.3);
  ContactInput c{1e-5, 0.2, 0.0, 5e-4, 2.45e-5};
  double xi = 0;
  const auto f = hertz_mindlin(c, m, 1e-6, xi);
  const double sn = 2 * m.e_star * std::sqrt(c.r_eff * c.delta_n);
  const double beta = beta_of_restitution(0.3);
  const double expect = 4.0 / 3.0 * m.e_star * std::sqrt(c.r_eff) * std::pow(c.delta_n, 1.5) -
                        2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(sn * c.m_eff) * c.v_n;
  EXPECT_NEAR(f.f_n, expect, 1e-12 * std::abs(expect));
  // Damping opposes approach and separation.
  ContactInput sep = c;
  sep.v_n = -0.2;
  double xi2 = 0;
  EXPECT_LT(hertz_mindlin(sep, m, 1e-6, xi2).f_n, 4.0 / 3.0 * m.e_star * std::sqrt(c.r_eff) * std::pow(c.delta_n, 1.5));
}

TEST(ContactLaw, ElasticNormalForceIsMinusEnergyGradient) {
  const PairMaterial m = mat(1.0);
  const double r = 5e-4;
  auto energy = [&](double d) { return 8.0 / 15.0 * m.e_star * std::sqrt(r) * std::pow(d, 2.5); };
  for (double d : {1e-7, 1e-6, 1e-5, 5e-5}) {
    const double h = d * 1e-4;
    const double fd = (energy(d + h) - energy(d - h)) / (2 * h);  // dU/d(delta) = repulsive force
    double xi = 0;
    const auto f = hertz_mindlin({d, 0, 0, r, 1e-5}, m, 1e-6, xi);
    EXPECT_NEAR(f.f_n, fd, 1e-7 * fd) << "delta = " << d;
  }
}

TEST(ContactLaw, TangentialSpringAndDampingBelowTheCap) {
  const PairMaterial m = mat(0.5, 10.0);  // large mu: no slip
  ContactInput c{2e-5, 0.0, 0.01, 5e-4, 2.45e-5};
  double xi = 3e-7;
  const double dt = 1e-6;
  const auto f = hertz_mindlin(c, m, dt, xi);
  const double st = 8 * m.g_star * std::sqrt(c.r_eff * c.delta_n);
  const double xi_new = 3e-7 + c.v_t * dt;
  EXPECT_DOUBLE_EQ(xi, xi_new);
  const double expect = -st * xi_new + 2 * std::sqrt(5.0 / 6.0) * beta_of_restitution(0.5) * std::sqrt(st * c.m_eff) * c.v_t;
  EXPECT_NEAR(f.f_t, expect, 1e-12 * std::abs(expect));
  EXPECT_LT(f.f_t, 0.0);  // opposes the sliding direction
}

TEST(ContactLaw, CoulombCapHoldsAlwaysAndResetsTheSpring) {
  Rng rng(7);
  for (int trial = 0; trial < 20000; ++trial) {
    const double mu = rng.uniform(0.0, 2.0), e = rng.uniform(0.0, 1.0);
    const PairMaterial m = mat(e, mu);
    ContactInput c{rng.uniform(1e-9, 1e-4), rng.uniform(-2, 2), rng.uniform(-2, 2), 5e-4, 2.45e-5};
    double xi = rng.uniform(-1e-4, 1e-4);
    const auto f = hertz_mindlin(c, m, 1e-6, xi);
    ASSERT_LE(std::abs(f.f_t), mu * std::max(f.f_n, 0.0) * (1 + 1e-12) + 1e-300) << trial;
    // On slip the spring matches the capped force: evaluating again with v_t = 0 and dt = 0 gives
    // at most the cap (the spring alone, without the damping part).
    if (std::abs(f.f_t) >= mu * std::max(f.f_n, 0.0) * (1 - 1e-12) && f.f_n > 0) {
      const double st = m.st_modulus * std::sqrt(c.r_eff * c.delta_n);
      const double damp = m.damp * std::sqrt(st * c.m_eff);
      EXPECT_NEAR(-st * xi - damp * c.v_t, f.f_t, 1e-9 * std::abs(f.f_t) + 1e-15);
    }
  }
}

TEST(ContactLaw, ClampRemovesAttraction) {
  Scene s = default_scene();
  s.material.restitution = 0.1;
  s.contact.clamp_attractive = true;
  const PairMaterial m = grain_grain_material(s);
  double xi = 0;
  const auto f = hertz_mindlin({1e-7, -1.0, 0, 5e-4, 2.45e-5}, m, 1e-6, xi);  // fast separation, tiny overlap
  EXPECT_EQ(f.f_n, 0.0);
  s.contact.clamp_attractive = false;
  xi = 0;
  EXPECT_LT(hertz_mindlin({1e-7, -1.0, 0, 5e-4, 2.45e-5}, grain_grain_material(s), 1e-6, xi).f_n, 0.0);
}
