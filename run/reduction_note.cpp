#include "run/reduction_note.hpp"

#include <fmt/format.h>

#include <cmath>

namespace hopper {
namespace {

std::string bias_text(const ReductionInfo& r) {
  return r.bias_lo_pct == r.bias_hi_pct ? fmt::format("{:+g} %", r.bias_lo_pct)
                                        : fmt::format("{:+g} to {:+g} %", r.bias_lo_pct, r.bias_hi_pct);
}

std::string overridden_text(const ReductionInfo& r) {
  if (r.overridden.empty()) return "";
  std::string keys;
  for (const auto& k : r.overridden) keys += (keys.empty() ? "" : ", ") + k;
  return fmt::format("; --set changed {} again: the measured bias may not apply", keys);
}

}  // namespace

ReductionInfo reduction_info(const Scene::Reduction& r) {
  const TargetSeries& q = target_series(r.quantity);
  ReductionInfo out;
  out.of = r.of, out.changes = r.changes;
  out.quantity = fmt::format("{}.{}", q.observer, q.series);
  out.bias_lo_pct = r.bias_lo_pct, out.bias_hi_pct = r.bias_hi_pct;
  out.measured = r.measured, out.source = r.source, out.overridden = r.overridden;
  return out;
}

std::string reduction_line(const ReductionInfo& r) {
  std::string changes;
  for (const auto& c : r.changes) changes += (changes.empty() ? "" : ", ") + c;
  return fmt::format("reduced setting of {} ({}): measured bias of {} {} against it{}; see {}{}", r.of, changes,
                     r.quantity, bias_text(r), r.measured.empty() ? "" : " (" + r.measured + ")", r.source,
                     overridden_text(r));
}

std::string reduction_beside_error(const Results& res) {
  if (!res.reduction) return "";
  const ReductionInfo& r = *res.reduction;
  const auto dot = r.quantity.find('.');
  const Estimate& e = res.estimate(r.quantity.substr(0, dot), r.quantity.substr(dot + 1));
  // A reduced value x = full (1 + b): the full setting's would be x / (1 + b), off by
  // |x b / (1 + b)|, told in units of this run's error bar.
  std::string beside;
  if (std::isfinite(e.mean) && e.stderr_ > 0) {
    const auto shift = [&](double pct) { return std::abs(e.mean * pct / (100 + pct)); };
    const double a = shift(r.bias_hi_pct) / e.stderr_, b = shift(r.bias_lo_pct) / e.stderr_;
    beside = fmt::format(" = {:.3g} to {:.3g} {}, {:.2g} to {:.2g}x this run's error bar (+- {:.3g})",
                         std::min(shift(r.bias_lo_pct), shift(r.bias_hi_pct)),
                         std::max(shift(r.bias_lo_pct), shift(r.bias_hi_pct)), e.unit, std::min(a, b), std::max(a, b),
                         e.stderr_);
  }
  return fmt::format("reduced setting of {}: {} measured {} against it{}; see {}{}", r.of, r.quantity, bias_text(r),
                     beside, r.source, overridden_text(r));
}

}  // namespace hopper
