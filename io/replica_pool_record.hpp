// One sweep point's replicas pooled: N independent piles of the same point (a seed each,
// study/replica_seeds.hpp), every one measured with its own within-run (block) error. The
// numbers are made by measure/replica_stats.hpp and written by io/sweep_table_io.hpp; this
// record sits in io/ so that the table's reader and `hopper compare` need no measure code.
#pragma once
#include <cmath>
#include <string>

namespace hopper {

// Which error a pooled estimate carries (the `*_error_used` column). Downstream (Beverloo
// fits, `hopper compare`) every consumer takes `err` and says which one it was.
inline constexpr const char* kErrorBetween = "between_replicas";  // s / sqrt(N), N >= 2
inline constexpr const char* kErrorBlockFloor = "block_floor";    // N >= 2, block / sqrt(N) > s / sqrt(N)
inline constexpr const char* kErrorOnePile = "block_one_pile";    // N = 1: the block error, pile scatter unknown
inline constexpr const char* kErrorNone = "none";                 // no replica had a value

struct ReplicaPool {
  int replicas = 0;          // replicas that had a value
  double mean = NAN;         // the unweighted mean over them (equal runs: equal weights)
  double se_between = NAN;   // s / sqrt(N), s the sample standard deviation (N >= 2)
  double block_err = NAN;    // the mean of the replicas' block errors
  double err = NAN;          // the pooled error: what every consumer uses
  std::string error_used = kErrorNone;
  // The replicas against their block errors: chi2 = sum (x_i - x_w)^2 / e_i^2 about the
  // weighted mean x_w, ndf = N - 1, p = P(chi^2_ndf >= chi2). A small p says the piles
  // scatter more than one run's error bar claims.
  double chi2 = NAN;
  int ndf = 0;
  double p_value = NAN;
};

}  // namespace hopper
