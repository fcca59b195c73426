#include "run/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace hopper {

Progress::Progress(bool enabled) : tty_(enabled && ::isatty(STDERR_FILENO)), enabled_(enabled) {}

void Progress::phase(const std::string& name, double sim_start_s, double sim_target_s, std::uint64_t step) {
  phase_ = name, t0_ = sim_start_s, target_ = sim_target_s, step0_ = step;
  wall0_ = last_ = std::chrono::steady_clock::now();
  if (enabled_ && !tty_) fmt::print(stderr, "[{}] from t = {:.4g} s\n", name, sim_start_s);
}

void Progress::update(double sim_s, std::uint64_t step, const std::string& note) {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(500)) return;
  last_ = now;
  const double wall = std::chrono::duration<double>(now - wall0_).count();
  const double rate = wall > 0 ? double(step - step0_) / wall : 0;
  const double frac = target_ > t0_ ? (sim_s - t0_) / (target_ - t0_) : 0;
  std::string eta = "?";
  if (frac > 0.001) {
    const int s = int(wall * (1 - frac) / frac);
    eta = fmt::format("{}m{:02d}s", s / 60, s % 60);
  }
  fmt::print(stderr, "\r\033[K[{}] t = {:.4f} s{}  {:.0f} steps/s  ETA {}{}{}", phase_, sim_s,
             target_ > t0_ ? fmt::format(" / {:.4g} s", target_) : std::string(), rate, eta, note.empty() ? "" : "  ",
             note);
  std::fflush(stderr);
}

void Progress::done(const std::string& summary) {
  if (!enabled_) return;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  fmt::print(stderr, "{}[{}] {} ({:.1f} s wall)\n", tty_ ? "\r\033[K" : "", phase_, summary, wall);
}

}  // namespace hopper
