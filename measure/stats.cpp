#include "stats.hpp"

#include <cmath>
#include <vector>

namespace hopper {
namespace {
struct MeanErr {
  double mean, err;
};
MeanErr blocked(std::span<const double> s, int blocks) {
  const std::size_t n = s.size();
  if (n == 0) return {NAN, NAN};
  if (blocks < 2 || n < std::size_t(blocks)) {
    double m = 0;
    for (double v : s) m += v;
    return {m / double(n), NAN};
  }
  std::vector<double> means(blocks, 0.0);
  for (int b = 0; b < blocks; ++b) {
    const std::size_t lo = n * b / blocks, hi = n * (b + 1) / blocks;
    for (std::size_t k = lo; k < hi; ++k) means[b] += s[k];
    means[b] /= double(hi - lo);
  }
  double m = 0, v = 0;
  for (double x : means) m += x;
  m /= blocks;
  for (double x : means) v += (x - m) * (x - m);
  v /= (blocks - 1);
  return {m, std::sqrt(v / blocks)};
}
}  // namespace

BlockEstimate block_average(std::span<const double> s, int blocks) {
  BlockEstimate e;
  const auto all = blocked(s, blocks);
  e.mean = all.mean, e.stderr_ = all.err, e.blocks = blocks;
  const std::size_t h = s.size() / 2;
  const int hb = std::max(2, blocks / 2);
  const auto a = blocked(s.subspan(0, h), hb), b = blocked(s.subspan(h), hb);
  e.first_half = a.mean, e.second_half = b.mean;
  const double comb = std::sqrt(a.err * a.err + b.err * b.err);
  e.steady = std::isfinite(comb) && std::abs(a.mean - b.mean) <= 3.0 * comb;
  return e;
}

}  // namespace hopper
