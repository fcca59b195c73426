#include "stats.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <vector>

namespace hopper {

MeanError mean_and_stderr(std::span<const double> x) {
  const auto n = static_cast<double>(x.size());
  if (x.empty()) return {NAN, NAN};
  double m = 0, ss = 0;
  for (double v : x) m += v;
  m /= n;
  if (x.size() < 2) return {m, NAN};
  for (double v : x) ss += (v - m) * (v - m);
  return {m, std::sqrt(ss / (n - 1) / n)};
}

double chi2_survival(double chi2, int ndf) {
  if (ndf <= 0) return NAN;
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(ndf), chi2));
}

namespace {

MeanError blocked(std::span<const double> s, int blocks) {
  const std::size_t n = s.size();
  if (n == 0) return {NAN, NAN};
  if (blocks < 2 || n < std::size_t(blocks)) return {mean_and_stderr(s).mean, NAN};
  std::vector<double> means(blocks, 0.0);
  for (int b = 0; b < blocks; ++b) {
    const std::size_t lo = n * b / blocks, hi = n * (b + 1) / blocks;
    for (std::size_t k = lo; k < hi; ++k) means[b] += s[k];
    means[b] /= double(hi - lo);
  }
  return mean_and_stderr(means);  // of the block means
}

}  // namespace

BlockEstimate block_average(std::span<const double> s, int blocks) {
  BlockEstimate e;
  const auto all = blocked(s, blocks);
  e.mean = all.mean, e.stderr_ = all.stderr_, e.blocks = blocks;
  const std::size_t h = s.size() / 2;
  const int hb = std::max(2, blocks / 2);
  const auto a = blocked(s.subspan(0, h), hb), b = blocked(s.subspan(h), hb);
  e.first_half = a.mean, e.second_half = b.mean;
  const double comb = std::sqrt(a.stderr_ * a.stderr_ + b.stderr_ * b.stderr_);
  e.steady = std::isfinite(comb) && std::abs(a.mean - b.mean) <= 3.0 * comb;
  return e;
}

PoissonBounds garwood_bounds(long long k, double confidence) {
  const double alpha = 1 - confidence, kd = static_cast<double>(k);
  const double lower = k == 0 ? 0.0 : boost::math::quantile(boost::math::chi_squared(2 * kd), alpha / 2) / 2;
  return {lower, boost::math::quantile(boost::math::chi_squared(2 * kd + 2), 1 - alpha / 2) / 2};
}

}  // namespace hopper
