// k's 95 % interval from the profile likelihood (measure/beverloo_profile.hpp) covers the
// true k in at least 90 % of 200 synthetic sweeps: Q = C sqrt(g) (D - k d)^1.5 with Gaussian
// noise of the stated sigma, from a seeded generator (the same draws on every run and
// platform: mt19937_64 is fully specified, Box-Muller written out here, since
// std::normal_distribution is not). An interval of delta chi^2 = 1 (68 %) would cover
// about 68 %: the test tells the two apart.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "measure/beverloo_fit.hpp"
#include "measure/beverloo_profile.hpp"

using namespace hopper;

namespace {

constexpr double kTrueK = 1.5, kC = 5e5, kD = 2e-3, kG = 9.81;

double law(double outlet_m) { return kC * std::sqrt(kG) * std::pow(outlet_m - kTrueK * kD, 1.5); }

struct Normal {
  std::mt19937_64 rng;
  double operator()() {
    const double u1 = (double(rng() >> 11) + 1) * 0x1p-53, u2 = double(rng() >> 11) * 0x1p-53;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }
};

std::vector<BeverlooPoint> synthetic(Normal& z, double rel_err) {
  std::vector<BeverlooPoint> pts;
  for (double D_mm : {8.0, 10.0, 12.0, 14.0, 16.0, 20.0}) {
    const double q = law(D_mm * 1e-3), e = rel_err * q;
    pts.push_back({D_mm * 1e-3, q + e * z(), e, true, ""});
  }
  return pts;
}

}  // namespace

TEST(BeverlooProfile, NoiselessPointsGiveTheTrueKAtTheMinimum) {
  Normal z{std::mt19937_64(1)};
  auto pts = synthetic(z, 0.02);
  for (auto& p : pts) p.q = law(p.outlet_m);
  const BeverlooProfile pr = profile_k(pts, kG, kD);
  EXPECT_NEAR(pr.k, kTrueK, 1e-6);
  EXPECT_NEAR(pr.c, kC, 1e-6 * kC);
  EXPECT_NEAR(pr.chi2, 0, 1e-9);
  EXPECT_EQ(pr.ndf, 4);
  EXPECT_LT(pr.k_lo, kTrueK);
  EXPECT_GT(pr.k_hi, kTrueK);
}

TEST(BeverlooProfile, IntervalCoversTheTrueKIn90PercentOf200Sweeps) {
  Normal z{std::mt19937_64(20)};
  int covered = 0, covered_68 = 0;
  for (int rep = 0; rep < 200; ++rep) {
    const auto pts = synthetic(z, 0.03);
    const BeverlooProfile pr = profile_k(pts, kG, kD);
    ASSERT_TRUE(std::isfinite(pr.k_lo) && std::isfinite(pr.k_hi)) << rep;  // 6 points at 3 %: closed
    ASSERT_LE(pr.k_lo, pr.k);
    ASSERT_GE(pr.k_hi, pr.k);
    covered += pr.k_lo <= kTrueK && kTrueK <= pr.k_hi;
    const BeverlooProfile one = profile_k(pts, kG, kD, 1.0);
    covered_68 += one.k_lo <= kTrueK && kTrueK <= one.k_hi;
  }
  EXPECT_GE(covered, 180) << "95 % intervals covered k in " << covered << " of 200";
  EXPECT_LT(covered_68, 170) << "68 % intervals covered k in " << covered_68 << " of 200";  // tells them apart
}

TEST(BeverlooProfile, NeedsThreePoints) {
  std::vector<BeverlooPoint> two = {{0.01, 1, 0.1, true, ""}, {0.012, 2, 0.1, true, ""}};
  EXPECT_THROW(profile_k(two, kG, kD), std::invalid_argument);
}

// Three points with 100 % errors do not pin k: the profile stays within 3.84 of its minimum
// up to the domain edge D_min = k d, and the interval says so (NaN: open), never clipped.
TEST(BeverlooProfile, AnIntervalReachingTheDomainEdgeIsOpen) {
  std::vector<BeverlooPoint> pts;
  for (double D_mm : {8.0, 9.0, 10.0}) pts.push_back({D_mm * 1e-3, law(D_mm * 1e-3), 1.0 * law(D_mm * 1e-3), true, ""});
  const BeverlooProfile pr = profile_k(pts, kG, kD);
  EXPECT_TRUE(std::isnan(pr.k_hi));
  EXPECT_LT(pr.k, 8e-3 / kD);  // the minimum lies inside the domain
}
