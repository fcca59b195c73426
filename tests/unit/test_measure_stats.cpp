// The small statistics rules kept once in measure/stats.hpp: the standard error of a list
// of values and the chi^2 survival function, against values worked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "measure/stats.hpp"

using namespace hopper;

TEST(MeasureStats, StandardErrorOfAList) {
  // 1, 2, 3, 4: mean 2.5, sum of squares 5, sd^2 = 5/3, stderr = sqrt(5/3/4).
  const std::vector<double> x = {1, 2, 3, 4};
  const MeanError e = mean_and_stderr(x);
  EXPECT_DOUBLE_EQ(e.mean, 2.5);
  EXPECT_DOUBLE_EQ(e.stderr_, std::sqrt(5.0 / 3.0 / 4.0));
  const std::vector<double> one = {7};
  EXPECT_DOUBLE_EQ(mean_and_stderr(one).mean, 7);
  EXPECT_TRUE(std::isnan(mean_and_stderr(one).stderr_));
  EXPECT_TRUE(std::isnan(mean_and_stderr(std::vector<double>{}).mean));
  // Block averaging is the standard error of the block means: 4 blocks of 2 values.
  const std::vector<double> s = {0, 2, 1, 3, 2, 4, 3, 5};  // block means 1, 2, 3, 4
  const BlockEstimate b = block_average(s, 4);
  EXPECT_DOUBLE_EQ(b.mean, 2.5);
  EXPECT_DOUBLE_EQ(b.stderr_, e.stderr_);
}

TEST(MeasureStats, Chi2SurvivalFunction) {
  // ndf = 2: P(chi^2 >= x) = exp(-x / 2); ndf = 1: erfc(sqrt(x / 2)).
  EXPECT_NEAR(chi2_survival(3.0, 2), std::exp(-1.5), 1e-14);
  EXPECT_NEAR(chi2_survival(3.84, 1), std::erfc(std::sqrt(3.84 / 2)), 1e-14);
  EXPECT_DOUBLE_EQ(chi2_survival(0.0, 5), 1.0);
  EXPECT_TRUE(std::isnan(chi2_survival(1.0, 0)));
}
