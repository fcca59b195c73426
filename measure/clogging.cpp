#include "clogging.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <queue>
#include <stdexcept>

#include "avalanche_stats.hpp"
#include "core/binary_io.hpp"
#include "io/snapshot_writer.hpp"

namespace hopper {
namespace {

double dist_to_segment(double px, double py, double x0, double x1, double y, double& cx) {
  cx = std::clamp(px, std::min(x0, x1), std::max(x0, x1));
  return std::hypot(px - cx, py - y);
}

}  // namespace

OutletGeometry OutletGeometry::of(const Scene& s) {
  const auto& h = s.hopper;
  return {0.5 * (h.width_m - h.outlet_m), 0.5 * (h.width_m + h.outlet_m), h.baffle_height_m, s.grains.small_diameter_m};
}

std::vector<std::uint32_t> find_arch(const Snapshot& s, const OutletGeometry& g) {
  const double tol = kContactTolerance * g.d_small_m;
  const double xc = 0.5 * (g.x_left_m + g.x_right_m);
  double r_max = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.active[k]) r_max = std::max(r_max, s.radius[k]);
  const double d_max = 2 * r_max, reach = 0.5 * (g.x_right_m - g.x_left_m) + kSearch * d_max;
  std::vector<std::size_t> c;  // candidates, snapshot indices
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.active[k] && s.y[k] > g.y_m - d_max && std::hypot(s.x[k] - xc, s.y[k] - g.y_m) < reach) c.push_back(k);
  const std::size_t n = c.size();
  if (n == 0) return {};
  // A grain touches a baffle near its tip: the left baffle runs from x = -inf (the side
  // wall) to x_left at y = Hb; only contact points within kTipRegion d_max of the tip count.
  auto touches = [&](std::size_t k, bool left) {
    double cx = 0;
    const double far = left ? g.x_left_m - 1e3 : g.x_right_m + 1e3;
    const double tip = left ? g.x_left_m : g.x_right_m;
    const double d = dist_to_segment(s.x[k], s.y[k], far, tip, g.y_m, cx);
    return d < s.radius[k] + tol && std::abs(cx - tip) <= kTipRegion * d_max;
  };
  // Dijkstra: node weight y - Hb + 2 r_max (> 0 for every candidate), path cost = sum.
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::ptrdiff_t> from(n, -1);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  auto weight = [&](std::size_t a) { return s.y[c[a]] - g.y_m + 2 * r_max; };
  for (std::size_t a = 0; a < n; ++a)
    if (touches(c[a], true)) cost[a] = weight(a), q.push({cost[a], a});
  while (!q.empty()) {
    const auto [ca, a] = q.top();
    q.pop();
    if (ca > cost[a]) continue;
    if (touches(c[a], false)) {  // the cheapest chain reaching the right baffle
      std::vector<std::uint32_t> ids;
      for (std::ptrdiff_t v = std::ptrdiff_t(a); v >= 0; v = from[std::size_t(v)]) ids.push_back(s.id[c[std::size_t(v)]]);
      std::reverse(ids.begin(), ids.end());
      return ids;
    }
    const std::size_t i = c[a];
    for (std::size_t b = 0; b < n; ++b) {
      const std::size_t j = c[b];
      if (b == a || std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]) >= s.radius[i] + s.radius[j] + tol) continue;
      const double nc = ca + weight(b);
      if (nc < cost[b]) cost[b] = nc, from[b] = std::ptrdiff_t(a), q.push({nc, b});
    }
  }
  return {};
}

Clogging::Clogging(const Scene& s, std::string out_dir)
    : counter_(s.hopper.baffle_height_m),
      geo_(OutletGeometry::of(s)),
      p_(s.clog),
      out_dir_(std::move(out_dir)),
      interval_s_(s.clog.interval_tau * std::sqrt(s.grains.small_diameter_m / s.gravity.effective())),
      rest_speed_m_s_(s.clog.rest_speed_ratio * std::sqrt(s.gravity.effective() * s.grains.small_diameter_m)),
      kick_speed_m_s_(s.clog.kick_speed_ratio * std::sqrt(s.gravity.effective() * s.grains.small_diameter_m)),
      m_small_(s.small_mass()) {}

void Clogging::begin_phase(PhaseKind k, const Snapshot& snap) {
  if (k != PhaseKind::open) return;
  counter_.update(snap);  // who is above the outlet when it opens
  opened_ = 1;
  last_exit_s_ = transient_end_s_ = last_t_s_ = snap.time_s;
  cur_ = {};
  cur_.start_s = cur_.end_s = cur_.flow_from_s = snap.time_s;  // the first avalanche, from the opening: not complete
}

double AvalancheRecord::flow_rate_kg_per_s() const {
  const double t = end_s - flow_from_s;
  return size > transient_grains && t > 0 ? (mass_kg - transient_mass_kg) / t : NAN;
}

void Clogging::end_phase(PhaseKind, const Snapshot& snap) {
  if (opened_) last_t_s_ = std::max(last_t_s_, snap.time_s);
}

std::int64_t Clogging::completed() const {
  return std::count_if(avalanches_.begin(), avalanches_.end(), [](const auto& a) { return a.complete != 0; });
}

bool Clogging::at_rest(const Snapshot& s) const {
  if (p_.rest_speed_ratio <= 0) return true;
  const double xc = 0.5 * (geo_.x_left_m + geo_.x_right_m), r = p_.outlet_radius_d * geo_.d_small_m;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.active[k] && std::hypot(s.x[k] - xc, s.y[k] - geo_.y_m) < r && std::hypot(s.vx[k], s.vy[k]) >= rest_speed_m_s_)
      return false;
  return true;
}

bool Clogging::stop_reached() const {
  const std::int64_t n = completed();
  if (p_.avalanches > 0 && n >= p_.avalanches) return true;
  if (p_.target_rel_error <= 0 || n < 10) return false;
  std::vector<std::int64_t> sizes;
  for (const auto& a : avalanches_)
    if (a.complete) sizes.push_back(a.size);
  try {
    const auto sum = summarize_avalanches(sizes);
    return sum.mean_ci_half_width <= p_.target_rel_error * sum.mean_size;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

void Clogging::observe_snapshot(const Snapshot& snap, PhaseKind phase, Actions& out) {
  if (!opened_) return;
  const double t_prev = last_t_s_, t = snap.time_s;
  const double mass = counter_.update(snap);
  const std::int64_t n = counter_.last_grains();
  last_t_s_ = t;
  if (n > 0) {
    last_exit_s_ = t, flowed_since_unclog_ = 1;
    if (clogged_) {  // the flow resumed by itself (clog.unclog = none): a new avalanche
      arches_.back().end_s = t_prev, arches_.back().cleared = 1, clogged_ = 0;
      cur_ = {};
      cur_.start_s = cur_.end_s = cur_.flow_from_s = transient_end_s_ = t_prev, cur_.complete = 1;
    }
  }
  if (!clogged_) {  // whole counting: the transient's grains too, and apart
    cur_.size += n, cur_.mass_kg += mass;
    if (n > 0) cur_.end_s = t;
    if (t <= transient_end_s_ + 1e-9) cur_.transient_grains += n, cur_.transient_mass_kg += mass;
  }
  if (!clogged_ && t - last_exit_s_ >= interval_s_ - 1e-9 && at_rest(snap)) on_clog(snap, phase, out);
  if (pending_stop_ && !stopped_ && is_measured(phase)) {
    out.stop_phase = true, stopped_ = 1;
    if (out.why.empty()) out.why = fmt::format("{} avalanches: clogging target reached", completed());
  }
}

void Clogging::on_clog(const Snapshot& snap, PhaseKind, Actions& out) {
  const double t = snap.time_s;
  ArchRecord a;
  a.t_s = t, a.end_s = NAN, a.blocked_since_s = last_exit_s_;
  a.ids = find_arch(snap, geo_);
  for (auto id : a.ids) a.species.push_back(snap.species[id]);
  a.retry = !flowed_since_unclog_;  // no grain at all since the action, transient included
  if (!a.retry) {
    cur_.arch_small = std::count(a.species.begin(), a.species.end(), 0);
    cur_.arch_big = std::int64_t(a.species.size()) - cur_.arch_small;
    avalanches_.push_back(cur_);
  }
  if (!out_dir_.empty()) {
    std::filesystem::create_directories(out_dir_ + "/clogs");
    write_snapshot_csv(fmt::format("{}/clogs/clog_{:04d}.csv", out_dir_, arches_.size() + 1), snap);
  }
  arches_.push_back(std::move(a));
  ArchRecord& arch = arches_.back();
  clogged_ = 1;
  cur_ = {};
  cur_.start_s = cur_.end_s = cur_.flow_from_s = t;
  out.why = fmt::format("clog {} at t = {:.3f} s: arch of {} grains{}", arches_.size(), t, arch.ids.size(),
                        arch.retry ? " (the last unclogging failed)" : "");
  if (stop_reached()) {
    pending_stop_ = 1;  // the run ends clogged; the measure phase stops (now, or when it starts)
    return;
  }
  if (p_.unclog == Scene::Unclog::none) {
    // With the rest test on, the arch and the grains around it are at rest: nothing will
    // move again, so an ordinary run ends here, clogged, instead of simulating a still pile.
    if (p_.rest_speed_ratio > 0) pending_stop_ = 1, out.why += ": the run ends clogged (clog.unclog = none)";
    return;
  }
  if (p_.unclog == Scene::Unclog::remove_arch && !arch.ids.empty()) {
    out.remove = arch.ids, out.remove_mode = RemoveMode::reenter;
    out.why += ", removed (re-enter at the top)";
  } else {  // kick, or no arch found to remove
    const double xc = 0.5 * (geo_.x_left_m + geo_.x_right_m), r = p_.kick_radius_d * geo_.d_small_m;
    for (std::size_t k = 0; k < snap.size(); ++k)
      if (snap.active[k] && std::hypot(snap.x[k] - xc, snap.y[k] - geo_.y_m) < r)
        out.kick.push_back({snap.id[k], snap.vx[k], kick_speed_m_s_, 0.0});
    out.why += fmt::format(", {} grains kicked up", out.kick.size());
  }
  out.insert_transient_s = p_.transient_s;
  arch.end_s = t, arch.cleared = 1;
  clogged_ = 0, flowed_since_unclog_ = 0;
  last_exit_s_ = t;  // the no-outflow clock restarts at the action
  cur_.complete = 1;
  cur_.start_s = cur_.end_s = t;  // the avalanche begins at the action ...
  cur_.flow_from_s = transient_end_s_ = t + p_.transient_s;  // ... its flow rate after the transient
}

namespace {
// The state's version, its first byte. States before it (sizes without the transient) began
// with the outlet counter's flag, 0 or 1.
constexpr std::uint8_t kStateVersion = 2;

void put_avalanche(std::ostream& o, const AvalancheRecord& a) {
  bin::put(o, a.size), bin::put(o, a.transient_grains), bin::put(o, a.mass_kg), bin::put(o, a.transient_mass_kg),
      bin::put(o, a.start_s), bin::put(o, a.end_s), bin::put(o, a.flow_from_s), bin::put(o, a.arch_small),
      bin::put(o, a.arch_big), bin::put(o, a.complete);
}
void get_avalanche(std::istream& i, AvalancheRecord& a) {
  bin::get(i, a.size), bin::get(i, a.transient_grains), bin::get(i, a.mass_kg), bin::get(i, a.transient_mass_kg),
      bin::get(i, a.start_s), bin::get(i, a.end_s), bin::get(i, a.flow_from_s), bin::get(i, a.arch_small),
      bin::get(i, a.arch_big), bin::get(i, a.complete);
}
}  // namespace

void Clogging::save(std::ostream& o) const {
  bin::put(o, kStateVersion);
  counter_.save(o);
  for (auto f : {opened_, clogged_, flowed_since_unclog_, pending_stop_, stopped_}) bin::put(o, f);
  bin::put(o, last_exit_s_), bin::put(o, transient_end_s_), bin::put(o, last_t_s_);
  put_avalanche(o, cur_);
  bin::put(o, std::uint64_t(avalanches_.size()));
  for (const auto& a : avalanches_) put_avalanche(o, a);
  bin::put(o, std::uint64_t(arches_.size()));
  for (const auto& a : arches_) {
    bin::put(o, a.t_s), bin::put(o, a.end_s), bin::put(o, a.blocked_since_s);
    bin::put_vec(o, a.ids), bin::put_vec(o, a.species);
    bin::put(o, a.retry), bin::put(o, a.cleared);
  }
}

void Clogging::load(std::istream& in) {
  std::uint8_t version = 0;
  bin::get(in, version);
  if (version != kStateVersion)
    throw std::runtime_error(
        version <= 1 ? "the clogging state is from before whole avalanche counting (issue 23: sizes now include "
                       "the post-unclog transient) and cannot be continued; run it again from the start "
                       "(without --resume, or remove its checkpoint.bin)"
                     : fmt::format("the clogging state has version {} (this build reads {})", version, kStateVersion));
  counter_.load(in);
  for (auto* f : {&opened_, &clogged_, &flowed_since_unclog_, &pending_stop_, &stopped_}) bin::get(in, *f);
  bin::get(in, last_exit_s_), bin::get(in, transient_end_s_), bin::get(in, last_t_s_);
  get_avalanche(in, cur_);
  std::uint64_t n = 0;
  bin::get(in, n);
  bin::require_records(in, n, 8 * 9 + 1, "clogging avalanches");
  avalanches_.assign(n, {});
  for (auto& a : avalanches_) get_avalanche(in, a);
  bin::get(in, n);
  bin::require_records(in, n, 8 * 3 + 16 + 2, "clogging arches");
  arches_.assign(n, {});
  for (auto& a : arches_) {
    bin::get(in, a.t_s), bin::get(in, a.end_s), bin::get(in, a.blocked_since_s);
    bin::get_vec(in, a.ids), bin::get_vec(in, a.species);
    bin::get(in, a.retry), bin::get(in, a.cleared);
  }
}

void Clogging::write(Measurement& m) const {
  if (!opened_) return;
  std::vector<AvalancheRecord> all = avalanches_;
  if (!clogged_ && cur_.size > 0) {  // the run ended flowing
    AvalancheRecord last = cur_;
    last.complete = 0, last.arch_small = last.arch_big = -1;
    all.push_back(last);
  }
  std::vector<std::int64_t> sizes;
  std::vector<double> durations;
  nlohmann::json av = nlohmann::json::array();
  for (const auto& a : all) {
    const double dur = a.duration_s();
    av.push_back({{"size", a.size},
                  {"mass_kg", a.mass_kg},
                  {"transient_mass_kg", a.transient_mass_kg},
                  {"duration_s", dur},
                  {"flow_rate_mS_per_s", a.flow_rate_kg_per_s() / m_small_},
                  {"arch_species_counts", a.arch_small < 0 ? nlohmann::json(nullptr)
                                                           : nlohmann::json::array({a.arch_small, a.arch_big})},
                  {"start_s", a.start_s},
                  {"transient_grains", a.transient_grains},
                  {"complete", a.complete != 0}});
    if (a.complete) sizes.push_back(a.size), durations.push_back(dur);
  }
  nlohmann::json arches = nlohmann::json::array(), events = nlohmann::json::array();
  std::int64_t clogs = 0, retries = 0;
  for (std::size_t k = 0; k < arches_.size(); ++k) {
    const auto& a = arches_[k];
    const double end = std::isfinite(a.end_s) ? a.end_s : last_t_s_;  // a clog standing at the end lasts to it
    arches.push_back({{"t_s", a.t_s}, {"end_s", end}, {"grain_ids", a.ids}, {"species", a.species}});
    events.push_back({{"blocked_since_s", a.blocked_since_s},
                      {"retry", a.retry != 0},
                      {"cleared", a.cleared != 0},
                      {"snapshot", out_dir_.empty() ? "" : fmt::format("clogs/clog_{:04d}.csv", k + 1)}});
    (a.retry ? retries : clogs) += 1;
  }
  m.values["clogs"] = double(clogs);
  m.values["unclog_retries"] = double(retries);
  m.values["avalanches"] = double(sizes.size());
  m.values["clogged_at_end"] = clogged_ ? 1 : 0;
  m.values["first_clog_s"] = arches_.empty() ? NAN : arches_.front().t_s;
  m.values["interval_s"] = interval_s_;
  m.values["target_avalanches"] = double(p_.avalanches);
  m.extra["avalanches"] = av;
  m.extra["avalanche_sizes"] = sizes;
  m.extra["arches"] = arches;
  m.extra["clog_events"] = events;
  m.extra["protocol"] = {{"unclog", p_.unclog == Scene::Unclog::none          ? "none"
                                    : p_.unclog == Scene::Unclog::remove_arch ? "remove_arch"
                                                                              : "kick"},
                         {"interval_tau", p_.interval_tau},
                         {"transient_s", p_.transient_s},
                         {"rest_speed_ratio", p_.rest_speed_ratio},
                         {"contact_tolerance_d", kContactTolerance},
                         {"tip_region_dmax", kTipRegion}};
  try {
    // Whole counting leaves no avalanche without an exit, so each has a duration > 0; the
    // guard stays for hand-made records.
    const bool timed = std::all_of(durations.begin(), durations.end(), [](double d) { return d > 0; });
    const AvalancheSummary s = summarize_avalanches(sizes, timed ? std::span<const double>(durations) : std::span<const double>{});
    m.values["mean_size"] = s.mean_size;
    m.values["mean_size_ci_lower"] = s.mean_ci.lower, m.values["mean_size_ci_upper"] = s.mean_ci.upper;
    m.values["mean_size_ci_clamped"] = s.mean_ci_clamped ? 1 : 0;  // lower end cut at 1 grain
    m.values["mean_size_rel_error"] = s.mean_ci_half_width / s.mean_size;
    m.values["mean_size_ci_exp_lower"] = s.mean_ci_exponential.lower;
    m.values["mean_size_ci_exp_upper"] = s.mean_ci_exponential.upper;
    m.values["size_sd"] = s.size_sd;
    m.values["clog_probability_per_grain"] = s.clog_probability_per_grain.estimate;
    m.values["clog_probability_per_grain_lower"] = s.clog_probability_per_grain.lower;
    m.values["clog_probability_per_grain_upper"] = s.clog_probability_per_grain.upper;
    if (timed) m.values["mean_duration_s"] = s.mean_duration_s.estimate, m.values["clog_rate_per_s"] = s.clog_rate_per_s.estimate;
    nlohmann::json sz = nlohmann::json::array(), pr = nlohmann::json::array();
    for (const auto& p : s.survival) sz.push_back(p.size), pr.push_back(p.probability);
    m.extra["survival"] = {{"size", sz}, {"probability", pr}};
    // The exponential tail from the median on (half the sizes: enough for a stable scale).
    std::vector<std::int64_t> sorted = sizes;
    std::sort(sorted.begin(), sorted.end());
    const std::int64_t s0 = sorted[(sorted.size() - 1) / 2];
    try {
      const ExponentialTail tail = fit_exponential_tail(sizes, s0);
      m.values["tail_start"] = double(tail.tail_start), m.values["tail_scale"] = tail.scale;
      m.values["tail_scale_err"] = tail.scale_err, m.values["tail_count"] = tail.tail_count;
    } catch (const std::invalid_argument&) {
    }
  } catch (const std::invalid_argument&) {  // fewer than 2 complete avalanches: no statistics
  }
}

}  // namespace hopper
