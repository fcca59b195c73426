#include "measure/replica_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "measure/stats.hpp"

namespace hopper {

ReplicaPool pool_replicas(std::span<const double> values, std::span<const double> block_errs) {
  if (values.size() != block_errs.size()) throw std::invalid_argument("pool_replicas: one block error per value");
  std::vector<double> x, ex, e;  // the values; those with an error and their errors
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) continue;
    x.push_back(values[i]);
    if (std::isfinite(block_errs[i]) && block_errs[i] > 0) ex.push_back(values[i]), e.push_back(block_errs[i]);
  }
  ReplicaPool p;
  p.replicas = int(x.size());
  if (x.empty()) return p;
  const MeanError m = mean_and_stderr(x);
  p.mean = m.mean;
  if (!e.empty()) {
    double sum = 0;
    for (double v : e) sum += v;
    p.block_err = sum / double(e.size());
  }
  if (x.size() == 1) {
    p.err = p.block_err;
    p.error_used = std::isfinite(p.err) ? kErrorOnePile : kErrorNone;
  } else {
    p.se_between = m.stderr_;
    const double floor = p.block_err / std::sqrt(double(x.size()));
    if (std::isfinite(floor) && floor > p.se_between) {
      p.err = floor, p.error_used = kErrorBlockFloor;
    } else {
      p.err = p.se_between, p.error_used = kErrorBetween;
    }
  }
  if (e.size() >= 2) {
    double sw = 0, swx = 0;
    for (std::size_t i = 0; i < e.size(); ++i) sw += 1 / (e[i] * e[i]), swx += ex[i] / (e[i] * e[i]);
    const double xw = swx / sw;
    double chi2 = 0;
    for (std::size_t i = 0; i < e.size(); ++i) chi2 += (ex[i] - xw) * (ex[i] - xw) / (e[i] * e[i]);
    p.chi2 = chi2, p.ndf = int(e.size()) - 1, p.p_value = chi2_survival(chi2, p.ndf);
  }
  return p;
}

ReplicaDecision decide_replicas(std::span<const ReplicaRunValue> runs, double target, int max_runs) {
  ReplicaDecision d;
  std::vector<double> x, e;
  bool all_done = true;
  for (const auto& r : runs) {
    all_done = all_done && r.done;
    if (r.counts) x.push_back(r.value), e.push_back(r.block_err);
  }
  d.runs = int(runs.size());
  d.pool = pool_replicas(x, e);
  d.replicas = d.pool.replicas;
  if (std::isfinite(d.pool.err) && std::isfinite(d.pool.mean) && d.pool.mean != 0)
    d.rel_err = d.pool.err / std::abs(d.pool.mean);
  if (!all_done) d.stop = kStopNotDone;
  else if (d.replicas >= kMinReplicasOnTarget && d.rel_err <= target) d.stop = kStopTarget;
  else if (d.runs >= max_runs) d.stop = kStopCap;
  else d.stop = kStopMore;
  return d;
}

}  // namespace hopper
