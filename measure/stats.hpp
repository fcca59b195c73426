// Means with error bars: of independent values (the standard error sd / sqrt(n)); of
// correlated time series, block averaging (the series is cut into B equal blocks; the
// error is the standard error of the block means) and a steadiness test (the halves'
// means agree within 3 combined errors); the chi^2 survival function of fits and tests;
// Garwood's Poisson interval. compare/ and the observers share these, one rule each.
#pragma once
#include <span>

namespace hopper {

struct BlockEstimate {
  double mean = 0, stderr_ = 0;  // mean and its standard error
  int blocks = 0;
  double first_half = 0, second_half = 0;  // block-averaged means of each half
  bool steady = false;
};

BlockEstimate block_average(std::span<const double> series, int blocks);

struct MeanError {
  double mean = 0, stderr_ = 0;
};
// The mean of x and its standard error sqrt(sum (x - mean)^2 / (n - 1) / n); NaN for an
// empty x, stderr_ NaN for one value.
MeanError mean_and_stderr(std::span<const double> x);

// P(chi^2_ndf >= chi2), the p-value of a chi^2 test or fit; NaN for ndf <= 0.
double chi2_survival(double chi2, int ndf);

// Garwood's exact interval of a Poisson count k at this confidence:
// [chi^2_{a/2}(2k)/2, chi^2_{1-a/2}(2k+2)/2], a = 1 - confidence (lower 0 for k = 0).
struct PoissonBounds {
  double lower = 0, upper = 0;
};
PoissonBounds garwood_bounds(long long k, double confidence);

}  // namespace hopper
