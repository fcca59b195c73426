// Progress of a long run: on a terminal, one line rewritten in place (phase, simulated
// time, steps/s, ETA) at most twice a second; in logs, one line per phase.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace hopper {

class Progress {
 public:
  explicit Progress(bool enabled);
  void phase(const std::string& name, double sim_start_s, double sim_target_s, std::uint64_t step);
  void update(double sim_s, std::uint64_t step, const std::string& note = {});
  void done(const std::string& summary);

 private:
  bool tty_, enabled_;
  std::string phase_;
  double t0_ = 0, target_ = 0;
  std::uint64_t step0_ = 0;
  std::chrono::steady_clock::time_point wall0_, last_;
};

}  // namespace hopper
