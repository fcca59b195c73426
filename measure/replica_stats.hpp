// Pooling N replicas of one sweep point (independent piles, each run's mean x_i with its
// block error e_i) into one estimate, and the chi^2 test of whether they agree with their
// block errors. The rule (physics.md §6.11):
//
//   mean      = (1/N) sum x_i                     (equal runs: equal weights)
//   SE_between = s / sqrt(N),  s^2 = sum (x_i - mean)^2 / (N - 1)
//   block     = (1/N) sum e_i
//   N = 1:  err = block, flagged "block_one_pile" (the pile-to-pile scatter is not known;
//           the LAMMPS cross-check found it twice one run's block error)
//   N >= 2: err = max(SE_between, block / sqrt(N)): the between-replica scatter is the
//           honest error of a mean over piles (it holds the pile-to-pile variation the
//           block error misses), but with few piles s is itself uncertain (N = 2: one
//           degree of freedom; s < 0.1 sigma one time in 12) and can come out by chance
//           below what the runs' own noise allows. block / sqrt(N) is the error of the mean
//           of N runs that scatter only by their block errors, a floor measured with many
//           degrees of freedom. "between_replicas" or "block_floor" says which won.
//   chi2 = sum (x_i - x_w)^2 / e_i^2 about the inverse-variance mean x_w, ndf = N - 1.
//
// Replicas with a value but no usable block error (NaN or <= 0) enter the mean and s, not
// the block mean nor the chi^2 (ndf counts those that enter).
#pragma once
#include <span>

#include "io/replica_pool_record.hpp"

namespace hopper {

ReplicaPool pool_replicas(std::span<const double> values, std::span<const double> block_errs);

// Adaptive replicas (physics.md §6.11): whether a point that has made these runs needs one
// more pile. A run `counts` when it finished steady and unclogged (what the pool admits);
// one that clogged or was unsteady is not a replica of N but is a run of the cap. The point
// stops on "target" when at least kMinReplicasOnTarget replicas pool to a relative error
// err / |mean| <= target; else on "cap" when it has made `max_runs` runs; else it needs
// "more". Never on the target with 2 replicas: s from 2 piles has one degree of freedom and
// is below 0.1 sigma once in 12, so a lucky pair would stop a point far short of its error.
inline constexpr int kMinReplicasOnTarget = 3;
inline constexpr const char* kStopTarget = "target";
inline constexpr const char* kStopCap = "cap";
inline constexpr const char* kStopMore = "more";          // not stopped: one more replica
inline constexpr const char* kStopNotDone = "not_done";   // a run did not finish: rerun the sweep

struct ReplicaRunValue {
  double value = NAN, block_err = NAN;
  bool counts = false;  // finished, steady, unclogged
  bool done = true;     // finished (results written); false: failed or not run
};

struct ReplicaDecision {
  const char* stop = kStopMore;
  int runs = 0;          // runs made (the cap counts these)
  int replicas = 0;      // replicas pooled (N)
  double rel_err = NAN;  // pooled err / |mean|
  ReplicaPool pool;
};

ReplicaDecision decide_replicas(std::span<const ReplicaRunValue> runs, double target, int max_runs);

}  // namespace hopper
