// The SIMD pair pass (engine/pair_kernel.hpp) against the scalar reference
// (engine/pair_force.hpp) on random contact configurations, on every SIMD target this
// CPU runs: the same bits for every pair (ARCHITECTURE.md, "Determinism"), in contact,
// apart, sliding, sticking, with and without friction, for any split of the pair range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

#include "core/contact_law.hpp"
#include "engine/pair_kernel.hpp"

using namespace hopper;

namespace {

struct Config {  // grains and candidate pairs, as the engine's arrays hold them
  std::vector<double> x, y, vx, vy, omega, radius, inv_mass;
  std::vector<std::uint32_t> i, j;
  std::vector<double> xi;
};

// Pairs of grains in random slots of the arrays (so the kernel gathers from all over), j at
// 0.9 to 1.1 times the contact distance from i (about half touch), some exactly at contact;
// springs from zero to far past the Coulomb cap.
Config random_config(std::size_t pairs, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t n = 2 * pairs;
  Config c;
  for (std::size_t a = 0; a < n; ++a) {
    const double r = (u(rng) < 0.5 ? 1e-3 : 1.2e-3) * (1 + 1e-3 * u(rng));
    c.x.push_back(0.1 * u(rng)), c.y.push_back(0.1 * u(rng));
    c.vx.push_back(u(rng) - 0.5), c.vy.push_back(u(rng) - 0.5), c.omega.push_back(200 * (u(rng) - 0.5));
    c.radius.push_back(r), c.inv_mass.push_back(1.0 / (2500 * M_PI * r * r * 1e-3));
  }
  std::vector<std::uint32_t> slot(n);
  for (std::size_t a = 0; a < n; ++a) slot[a] = std::uint32_t(a);
  std::shuffle(slot.begin(), slot.end(), rng);
  for (std::size_t k = 0; k < pairs; ++k) {
    const std::uint32_t a = std::min(slot[2 * k], slot[2 * k + 1]), b = std::max(slot[2 * k], slot[2 * k + 1]);
    const double rs = c.radius[a] + c.radius[b], phi = 2 * M_PI * u(rng);
    const double dist = k % 17 == 0 ? rs : rs * (0.9 + 0.2 * u(rng));
    c.x[b] = c.x[a] + dist * std::cos(phi), c.y[b] = c.y[a] + dist * std::sin(phi);
    c.i.push_back(a), c.j.push_back(b);
    c.xi.push_back(k % 3 == 0 ? 0.0 : 1e-4 * (u(rng) - 0.5) * (k % 5 == 0 ? 100 : 1));
  }
  return c;
}

struct Out {
  std::vector<double> xi, fx, fy, ft;
};

Out run_pass(const Config& c, const PairMaterial& m, bool friction, const std::vector<std::size_t>& cuts) {
  Out o{c.xi, std::vector<double>(c.i.size(), 7.0), std::vector<double>(c.i.size(), 7.0),
        std::vector<double>(c.i.size(), 7.0)};
  const PairArrays p{c.x.data(), c.y.data(),  c.vx.data(),   c.vy.data(),   c.omega.data(),
                     c.radius.data(), c.inv_mass.data(), c.i.data(), c.j.data(), o.xi.data(),
                     o.fx.data(), o.fy.data(), o.ft.data()};
  std::size_t k0 = 0;
  for (std::size_t k1 : cuts) pair_pass(p, m, 1e-6, friction, k0, k1), k0 = k1;
  pair_pass(p, m, 1e-6, friction, k0, c.i.size());
  return o;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

PairMaterial material(double mu, bool clamp) {
  PairMaterial m;
  m.e_star = 5.49e8, m.g_star = 1.13e8, m.st_modulus = 8 * m.g_star;
  m.damp = -2 * std::sqrt(5.0 / 6.0) * beta_of_restitution(0.5), m.mu = mu, m.clamp_attractive = clamp;
  return m;
}

class PairKernel : public ::testing::Test {
 protected:
  void TearDown() override { select_simd_target("auto"); }
};

}  // namespace

TEST_F(PairKernel, EveryTargetGivesTheScalarReferenceBits) {
  const Config c = random_config(20011, 7);  // an odd count: every target has a tail
  const std::vector<std::size_t> none, odd_cuts{1, 37, 38, 5003, 12000, 12001};
  struct Case {
    double mu;
    bool friction, clamp;
  };
  for (const Case cs : {Case{0.5, true, false}, Case{0.5, true, true}, Case{0.0, false, false}}) {
    const PairMaterial m = material(cs.mu, cs.clamp);
    select_simd_target("scalar");
    const Out ref = run_pass(c, m, cs.friction, none);
    std::size_t touching = 0, slipping = 0;
    for (std::size_t k = 0; k < c.i.size(); ++k) {
      touching += ref.fx[k] != 0.0;
      const double f2 = ref.fx[k] * ref.fx[k] + ref.fy[k] * ref.fy[k], f_n = std::sqrt(f2 - ref.ft[k] * ref.ft[k]);
      slipping += cs.friction && ref.ft[k] != 0.0 && std::abs(std::abs(ref.ft[k]) - cs.mu * f_n) < 1e-6 * f_n;
    }
    // The configuration exercises what it should: contacts and gaps, and (with friction) slip.
    EXPECT_GT(touching, c.i.size() / 4);
    EXPECT_LT(touching, 3 * c.i.size() / 4);
    if (cs.friction) {
      EXPECT_GT(slipping, 100u);
    }
    for (const std::string& t : simd_targets_available()) {
      select_simd_target(t);
      EXPECT_EQ(simd_target(), t);
      for (const auto* cuts : {&none, &odd_cuts}) {
        const Out o = run_pass(c, m, cs.friction, *cuts);
        EXPECT_TRUE(same_bits(o.fx, ref.fx)) << t << " mu " << cs.mu;
        EXPECT_TRUE(same_bits(o.fy, ref.fy)) << t << " mu " << cs.mu;
        EXPECT_TRUE(same_bits(o.ft, ref.ft)) << t << " mu " << cs.mu;
        EXPECT_TRUE(same_bits(o.xi, ref.xi)) << t << " mu " << cs.mu;
      }
    }
  }
}

TEST_F(PairKernel, TheReferenceIsTheContactLaw) {
  // pair_force_one against hertz_mindlin written out for one sliding pair (the oracle's oracle).
  const PairMaterial m = material(0.5, false);
  Config c;
  c.x = {0.0, 1.9e-3}, c.y = {0.0, 0.0}, c.vx = {0.1, -0.1}, c.vy = {0.05, 0.0}, c.omega = {3.0, -1.0};
  c.radius = {1e-3, 1e-3}, c.inv_mass = {400.0, 400.0}, c.i = {0}, c.j = {1}, c.xi = {1e-6};
  select_simd_target("scalar");
  const Out o = run_pass(c, m, true, {});
  // n from b to a = (-1, 0), t = (n_y, -n_x) = (0, 1).
  ContactInput in{0.1e-3, 0.2, 0.05 + 3e-3 - 1e-3, 0.5e-3, 1.0 / 800};
  double xi = 1e-6;
  const ContactForce f = hertz_mindlin(in, m, 1e-6, xi);
  EXPECT_NEAR(o.fx[0], -f.f_n, 1e-12 * std::abs(f.f_n));
  EXPECT_NEAR(o.fy[0], f.f_t, 1e-12 * std::abs(f.f_n));
  EXPECT_NEAR(o.ft[0], f.f_t, 1e-12 * std::abs(f.f_n));
  EXPECT_NEAR(o.xi[0], xi, 1e-12 * std::abs(xi));
}

TEST_F(PairKernel, UnknownOrUnsupportedTargetsAreRefused) {
  EXPECT_THROW(select_simd_target("avx1024"), std::invalid_argument);
  const auto all = simd_targets_available();
  EXPECT_EQ(all.back(), "scalar");
  if (std::find(all.begin(), all.end(), "avx512") == all.end()) {
    EXPECT_THROW(select_simd_target("avx512"), std::invalid_argument);
  }
  select_simd_target("auto");
  EXPECT_EQ(simd_target(), all.front());
}
