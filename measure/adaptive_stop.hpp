// Adaptive runs (issue 8.5): spend simulated time only where the answer needs it.
// - Steady-state detection after the opening: at the end of the transient the outlet
//   flow over the last transient_s must be steady (its halves agree within 3 combined
//   block errors, and grains leave); if not, the transient is extended by transient_s,
//   up to run.max_transient_s.
// - Error target: while measuring, once at least run.min_duration_s is measured, the run
//   stops as soon as the block-averaged relative standard error of run.target_quantity is
//   at most run.target_rel_error and its halves agree; run.duration_s is the cap.
// It decides from the series other observers keep (Observer::series_data), so it counts
// nothing twice; it writes what it decided, so a user sees what the error bar means.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"

namespace hopper {

class AdaptiveStop final : public Observer {
 public:
  explicit AdaptiveStop(const Scene& s);
  void bind(const std::vector<std::unique_ptr<Observer>>& all) override { all_ = &all; }
  std::string name() const override { return "adaptive"; }
  void observe(const Sample& s, Actions& out) override;
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;

 private:
  const std::vector<double>* find(const std::string& observer, const std::string& key) const;
  const std::vector<std::unique_ptr<Observer>>* all_ = nullptr;
  double sample_s_, transient_s_, max_transient_s_, target_, min_duration_s_;
  int blocks_;
  TargetSeries quantity_;
  double transient_used_s_ = 0;
  std::uint8_t transient_steady_ = 0, reached_ = 0;
  double measured_s_ = 0, rel_error_ = NAN;
};

}  // namespace hopper
