// Measurement building blocks: exact disk areas, block averages, the outlet counter, hashes.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "io/sha256.hpp"
#include "measure/disk_area.hpp"
#include "measure/outlet_flow.hpp"
#include "measure/stats.hpp"

using namespace hopper;

TEST(DiskArea, MatchesFineGridIntegration) {
  Rng rng(3);
  for (int t = 0; t < 30; ++t) {
    const double cx = rng.uniform(-1, 1), cy = rng.uniform(-1, 1), r = rng.uniform(0.2, 1.0);
    const double x0 = rng.uniform(-1.5, 0.5), y0 = rng.uniform(-1.5, 0.5);
    const double x1 = x0 + rng.uniform(0.1, 2), y1 = y0 + rng.uniform(0.1, 2);
    const int n = 1500;
    double sum = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x = x0 + (i + 0.5) * (x1 - x0) / n, y = y0 + (j + 0.5) * (y1 - y0) / n;
        sum += (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r;
      }
    const double grid = sum * (x1 - x0) * (y1 - y0) / (double(n) * n);
    EXPECT_NEAR(disk_rect_area(cx, cy, r, x0, y0, x1, y1), grid, 2e-3 * r * r + 1e-4) << t;
  }
  EXPECT_DOUBLE_EQ(disk_rect_area(0, 0, 1, -2, -2, 2, 2), M_PI);
  EXPECT_NEAR(disk_rect_area(0, 0, 1, 0, 0, 2, 2), M_PI / 4, 1e-14);
  EXPECT_NEAR(disk_rect_area(0, 0, 1, -2, 0, 2, 2), M_PI / 2, 1e-14);
  // A partition of the plane into cells adds up to the disk.
  double total = 0;
  for (int i = -3; i < 3; ++i)
    for (int j = -3; j < 3; ++j) total += disk_rect_area(0.13, -0.07, 0.9, 0.37 * i, 0.41 * j, 0.37 * (i + 1), 0.41 * (j + 1));
  EXPECT_NEAR(total, M_PI * 0.81, 1e-12);
}

TEST(Stats, BlockAverageOfWhiteNoise) {
  Rng rng(5);
  std::vector<double> v(10000);
  for (auto& x : v) x = 3.0 + rng.uniform(-1, 1);
  const auto e = block_average(v, 10);
  EXPECT_NEAR(e.mean, 3.0, 4 * e.stderr_);
  EXPECT_NEAR(e.stderr_, std::sqrt(1.0 / 3.0 / 10000), 0.5 * std::sqrt(1.0 / 3.0 / 10000));
  EXPECT_TRUE(e.steady);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] += 1e-3 * double(k);  // a drift of 10 over the series
  EXPECT_FALSE(block_average(v, 10).steady);
}

TEST(OutletFlow, CountsCrossingsAndRecycledGrains) {
  Snapshot s;
  s.resize(3);
  for (int k = 0; k < 3; ++k) s.id[k] = k, s.mass[k] = 1.0 + k, s.active[k] = 1, s.generation[k] = 0;
  s.y = {0.05, 0.05, 0.005};
  OutletFlowCounter c(0.01);
  EXPECT_EQ(c.update(s), 0.0);
  s.y = {0.005, 0.05, 0.004};  // grain 0 crossed down
  EXPECT_DOUBLE_EQ(c.update(s), 1.0);
  s.y = {0.003, 0.4, 0.003};   // grain 1 went through and was recycled to the top
  s.generation[1] = 1;
  EXPECT_DOUBLE_EQ(c.update(s), 2.0);
  s.y = {0.02, 0.4, 0.003};    // grain 0 bounced back up
  EXPECT_DOUBLE_EQ(c.update(s), -1.0);
}

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(std::string(1000, 'a')).substr(0, 16), "41edece42d63e8d9");
}
