// Means with error bars from correlated time series: block averaging (the series is
// cut into B equal blocks; the error is the standard error of the block means), and a
// steadiness test (the halves' means agree within 3 combined errors).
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

}  // namespace hopper
