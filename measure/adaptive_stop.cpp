#include "adaptive_stop.hpp"

#include <cmath>
#include <span>

#include "core/binary_io.hpp"
#include "stats.hpp"

namespace hopper {

AdaptiveStop::AdaptiveStop(const Scene& s)
    : sample_s_(s.run.sample_interval_s),
      transient_s_(s.run.transient_s),
      max_transient_s_(s.run.max_transient_s),
      target_(s.run.target_rel_error),
      min_duration_s_(s.run.min_duration_s),
      blocks_(int(s.run.block_count)),
      quantity_(target_series(s.run.target_quantity)) {}

const std::vector<double>* AdaptiveStop::find(const std::string& observer, const std::string& key) const {
  if (!all_) return nullptr;
  for (const auto& o : *all_)
    if (o->name() == observer) return o->series_data(key);
  return nullptr;
}

void AdaptiveStop::observe(const Sample& s, Actions& out) {
  if (s.phase == PhaseKind::transient) {
    transient_used_s_ += s.dt_s;
    if (s.index + 1 != s.samples || max_transient_s_ <= transient_s_) return;
    const auto* flow = find("outlet_flow", "transient_flow_rate");
    if (!flow || flow->empty()) return;
    // The last transient_s of the transient: steady, and grains leave.
    const std::size_t n = std::min(flow->size(), std::size_t(std::max<long long>(8, std::llround(transient_s_ / sample_s_))));
    const auto last = std::span<const double>(*flow).last(n);
    const BlockEstimate e = block_average(last, std::max(4, std::min(blocks_, int(n / 2))));
    transient_steady_ = e.steady && e.mean > 0;
    if (!transient_steady_ && transient_used_s_ + 0.5 * sample_s_ < max_transient_s_) {
      out.insert_transient_s = std::min(transient_s_, max_transient_s_ - transient_used_s_);
      out.why = "flow not yet steady: transient extended";
    }
    return;
  }
  if (!is_measured(s.phase)) return;
  measured_s_ += s.dt_s;
  if (target_ <= 0 || measured_s_ + 0.5 * sample_s_ < min_duration_s_) return;
  const auto* series = find(quantity_.observer, quantity_.series);
  if (!series || series->size() < std::size_t(2 * blocks_)) return;
  const BlockEstimate e = block_average(*series, blocks_);
  rel_error_ = std::abs(e.stderr_ / e.mean);
  if (std::isfinite(rel_error_) && rel_error_ <= target_ && e.steady) {
    reached_ = 1;
    out.stop_phase = true;
    out.why = "error target reached";
  }
}

void AdaptiveStop::save(std::ostream& o) const {
  bin::put(o, transient_used_s_), bin::put(o, transient_steady_), bin::put(o, reached_), bin::put(o, measured_s_),
      bin::put(o, rel_error_);
}

void AdaptiveStop::load(std::istream& in) {
  bin::get(in, transient_used_s_), bin::get(in, transient_steady_), bin::get(in, reached_), bin::get(in, measured_s_),
      bin::get(in, rel_error_);
}

void AdaptiveStop::write(Measurement& m) const {
  m.values["transient_used_s"] = transient_used_s_;
  if (max_transient_s_ > transient_s_) m.values["transient_steady"] = transient_steady_;
  m.values["measured_s"] = measured_s_;
  if (target_ > 0) {
    m.values["target_rel_error"] = target_;
    m.values["target_reached"] = reached_;
    m.values["rel_error_at_stop"] = rel_error_;
    m.extra["target_quantity"] = std::string(quantity_.observer) + "." + quantity_.series;
  }
}

}  // namespace hopper
