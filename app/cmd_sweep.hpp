// `hopper sweep SWEEP.toml`: runs (or writes out for GNU parallel / Slurm, or merges) a sweep.
#pragma once
#include <csignal>
#include <string>
#include <vector>

namespace hopper {

struct SweepArgs {
  std::string file, out, emit;
  std::vector<std::string> sets;
  int jobs = 0, threads = 0;  // 0: the sweep file's (or its default)
  bool merge = false, quiet = false;
};

// Exit code: 0 every run done, 1 some failed or are not done (listed), 2 bad input.
int cmd_sweep(const SweepArgs& a, const volatile std::sig_atomic_t* stop);

}  // namespace hopper
