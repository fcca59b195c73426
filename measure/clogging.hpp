// Clogging (physics.md §6.6, issue 11), from snapshots only, so both engines share it.
//
// A clog: no grain has left through the outlet (crossed y = Hb downwards, counted by the
// OutletFlowCounter of outlet_flow.hpp) for clog.interval_tau x tau of simulated time,
// tau = sqrt(d_S / g*), and every grain within clog.outlet_radius_d x d_S of the outlet
// centre (W/2, Hb) is slower than clog.rest_speed_ratio x sqrt(g* d_S). The clog's time
// is the sample at which both hold (the snapshot written to RUN_DIR/clogs/); the flow
// stopped at the last exit before it.
//
// The arch (find_arch): the lowest chain of touching grains from the left baffle's tip
// region to the right one's. Contacts are geometric: centre distance < r_i + r_j +
// kContactTolerance d_S (0.05 d_S: above the DEM's overlaps (< 1e-2 d_S at rest) being
// negative gaps, and above Box2D's linear slop of 0.005 m / length_scale, about 0.01
// d_S at the default scale, so a resting contact of either engine is seen); a grain
// touches a baffle when its centre is within r + tolerance of the baffle segment at a
// point no farther than kTipRegion d_max from the tip (3 d_max: at D/d = 2 an arch can rest
// on a buttress of grains whose foot is 1.85 d from the tip, so 1.5 d_max missed it). Among the chains, Dijkstra picks
// the one with the least sum of (y_i - Hb + 2 r_max) over its grains: the lowest and
// shortest, i.e. the grains that actually bear the load over the gap, not a chain
// running higher in the pile. Candidates: grains within D/2 + kSearch d_max of the
// outlet centre, centre above Hb - d_max.
//
// Avalanches (whole, issue 23): every grain (and its mass) that leaves between an
// unclogging and the next clog, the experiments' definition. An avalanche begins at the
// unclogging action (clog.unclog: remove_arch -> the arch grains re-enter at the top; kick ->
// grains within clog.kick_radius_d get an upward velocity) or, unclog none, at the sample
// before flow resumed by itself; it ends in a clog (end_s: its last exit). After an action a
// transient of clog.transient_s runs: its grains are part of the avalanche and also recorded
// apart (transient_grains, transient_mass_kg, "of which in the transient") because the
// transient only keeps grains out of flow-rate statistics (the avalanche's flow rate is over
// the grains after it). An action after which no grain at all leaves, transient included,
// before the next clog failed: that clog is a retry (a new arch record, no avalanche), so no
// avalanche has size 0. Complete: begun by an action or by resumed flow, ended in a clog;
// the first one (from the opening) and the one running when the run ends are recorded, not
// complete. Statistics (measure/avalanche_stats) and the stop on clog.avalanches /
// clog.target_rel_error use the complete ones' whole sizes.
//
// Results (measurement "clogging"): values clogs, unclog_retries, avalanches (complete),
// clogged_at_end, first_clog_s, interval_s, target_avalanches, and from the complete sizes
// mean_size with its Student-t CI, size_sd, clog_probability_per_grain (clogs per escaped
// grain, transient grains included), mean_duration_s and clog_rate_per_s (durations from the
// start to the last exit), tail_*. extra.avalanches: per avalanche {size (whole),
// transient_grains, mass_kg (whole), transient_mass_kg, duration_s, flow_rate_mS_per_s (the
// grains after the transient over the time from its end to the last exit; null without
// any), arch_species_counts, start_s, complete}; extra.avalanche_sizes (the complete ones),
// arches, clog_events, survival, protocol. Runs before issue 23 counted size without the
// transient; their checkpoints are refused (Clogging::load).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "observer.hpp"
#include "outlet_flow.hpp"

namespace hopper {

inline constexpr double kContactTolerance = 0.05;  // x d_S, see above
inline constexpr double kTipRegion = 3.0;          // x d_max
inline constexpr double kSearch = 4.0;             // x d_max

struct OutletGeometry {
  double x_left_m, x_right_m, y_m;  // the baffle tips (x_left, y) and (x_right, y)
  double d_small_m;
  static OutletGeometry of(const Scene& s);
};

// The arch's grain ids, from the left baffle to the right; empty when no chain spans the outlet.
std::vector<std::uint32_t> find_arch(const Snapshot& s, const OutletGeometry& g);

struct AvalancheRecord {
  std::int64_t size = 0;              // every grain that left, from start_s to the clog
  std::int64_t transient_grains = 0;  // of which in the post-unclog transient
  double mass_kg = 0, transient_mass_kg = 0;  // likewise
  double start_s = 0, end_s = 0;      // the action (or resumed flow, or the opening) / the last exit
  double flow_from_s = 0;             // the transient's end (start_s without one): flow rates from here
  std::int64_t arch_small = 0, arch_big = 0;  // the arch that ended it (-1: run ended flowing)
  std::uint8_t complete = 0;
  double duration_s() const { return end_s - start_s; }
  double flow_rate_kg_per_s() const;  // after the transient; NaN without a grain after it
};

struct ArchRecord {
  double t_s = 0, end_s = 0;         // detected (the snapshot's time) / cleared
  double blocked_since_s = 0;        // the last exit before it
  std::vector<std::uint32_t> ids;
  std::vector<std::uint8_t> species;
  std::uint8_t retry = 0;            // the previous unclogging action failed
  std::uint8_t cleared = 0;
};

class Clogging final : public Observer {
 public:
  Clogging(const Scene& s, std::string out_dir);
  std::string name() const override { return "clogging"; }
  void begin_phase(PhaseKind k, const Snapshot& snap) override;
  void end_phase(PhaseKind k, const Snapshot& snap) override;
  void observe(const Sample& s, Actions& out) override { observe_snapshot(s.snap, s.phase, out); }
  void on_edit(const Snapshot& after, std::span<const std::uint32_t> ids) override { counter_.resync(after, ids); }
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& out) const override;

  // The observer's work on one sample (tests drive it with hand-made snapshots).
  void observe_snapshot(const Snapshot& snap, PhaseKind phase, Actions& out);
  const std::vector<AvalancheRecord>& avalanches() const { return avalanches_; }
  const std::vector<ArchRecord>& arches() const { return arches_; }
  std::int64_t completed() const;
  bool clogged() const { return clogged_ != 0; }

 private:
  bool at_rest(const Snapshot& snap) const;
  void on_clog(const Snapshot& snap, PhaseKind phase, Actions& out);
  bool stop_reached() const;

  OutletFlowCounter counter_;
  OutletGeometry geo_;
  Scene::Clog p_;
  std::string out_dir_;
  double interval_s_, rest_speed_m_s_, kick_speed_m_s_, m_small_;
  // State (all in checkpoints).
  std::uint8_t opened_ = 0, clogged_ = 0, flowed_since_unclog_ = 1, pending_stop_ = 0, stopped_ = 0;
  double last_exit_s_ = 0, transient_end_s_ = 0, last_t_s_ = 0;
  AvalancheRecord cur_;
  std::vector<AvalancheRecord> avalanches_;
  std::vector<ArchRecord> arches_;
};

}  // namespace hopper
