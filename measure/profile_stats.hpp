// Block averages for the observers' per-sample series and sample-major tables (one row per
// measured sample, one column per sector or cell). A sample in which a region held no grain
// area has no mean velocity there (NaN); such samples are left out of that region's average.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "io/results_record.hpp"
#include "stats.hpp"

namespace hopper {

inline BlockEstimate finite_block_average(const std::vector<double>& s, int blocks) {
  std::vector<double> f;
  f.reserve(s.size());
  for (double v : s)
    if (std::isfinite(v)) f.push_back(v);
  if (f.empty()) return {NAN, NAN, blocks, NAN, NAN, false};
  return block_average(f, blocks);
}

inline Estimate to_estimate(const BlockEstimate& b, const std::string& unit) {
  return {b.mean, b.stderr_, unit, b.blocks, b.first_half, b.second_half, b.steady};
}

// Column k of a sample-major table with `width` columns.
inline std::vector<double> table_column(const std::vector<double>& t, std::size_t width, std::size_t k) {
  std::vector<double> c;
  c.reserve(t.size() / width);
  for (std::size_t i = k; i < t.size(); i += width) c.push_back(t[i]);
  return c;
}

// The time-averaged profile of a sample-major table: per column, the block-averaged mean
// and its standard error over the samples where it is finite.
inline Profile table_profile(const std::vector<double>& t, std::size_t width, int blocks, std::vector<double> x,
                             std::string x_name, std::string x_unit, std::string unit) {
  Profile p{std::move(x_name), std::move(x_unit), std::move(unit), std::move(x), {}, {}};
  for (std::size_t k = 0; k < width; ++k) {
    const BlockEstimate b = finite_block_average(table_column(t, width, k), blocks);
    p.mean.push_back(b.mean), p.stderr_.push_back(b.stderr_);
  }
  return p;
}

}  // namespace hopper
