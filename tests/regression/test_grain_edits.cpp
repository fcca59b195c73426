// Grain edits (the unclogging actions of core/simulator.hpp: remove with re-entry or
// for good, kick) in both engines, starting from the small hopper's settled pile; the
// outlet-flow observer around an edit; and the run loop's actions (measure/observer.hpp:
// edits, insert_transient_s, stop_phase) through run_scene with a test observer
// (RunOptions::extra_observers), including a checkpoint taken right after an edit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numeric>
#include <sstream>

#include "core/binary_io.hpp"
#include "core/hopper_walls.hpp"
#include "core/segment_geometry.hpp"
#include "measure/outlet_flow.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {


std::string tmpdir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("hopper_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

Snapshot snapshot_of(const Simulator& sim) {
  Snapshot s;
  sim.snapshot(s);
  return s;
}

// Mass of the grains that are active and not in `without`, summed in id order.
double active_mass(const Snapshot& s, std::span<const std::uint32_t> without = {}) {
  double m = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.active[k] && std::find(without.begin(), without.end(), s.id[k]) == without.end()) m += s.mass[k];
  return m;
}

double total_mass(const Snapshot& s) { return std::accumulate(s.mass.begin(), s.mass.end(), 0.0); }

// Three active grains: the lowest, one at mid height and the highest (in id order).
std::vector<std::uint32_t> low_mid_high(const Snapshot& s) {
  std::vector<std::uint32_t> by_y;
  for (std::uint32_t k = 0; k < s.size(); ++k)
    if (s.active[k]) by_y.push_back(k);
  std::sort(by_y.begin(), by_y.end(), [&](auto a, auto b) { return s.y[a] < s.y[b]; });
  std::vector<std::uint32_t> ids = {by_y.front(), by_y[by_y.size() / 2], by_y.back()};
  std::sort(ids.begin(), ids.end());
  return ids;
}

// How far a re-entered grain may seem to overlap: DEM places it in double precision
// where free_spot_x found no overlap; Box2D keeps positions in float, rounded to
// FLT_EPSILON/2 of the coordinate (whatever the length scale), a few such roundings.
double placement_tolerance_m(const std::string& engine, const Scene& s) {
  const double span = std::max(s.hopper.width_m, s.hopper.height_m);
  return engine == "dem" ? 1e-12 * span : 8 * FLT_EPSILON * span;
}

std::unique_ptr<Simulator> engine_on_pile(const Scene& s, const std::string& engine) {
  auto sim = make_engine(s, engine, 1);
  test::load_pile_of(s, *sim);
  return sim;
}

class GrainEdits : public ::testing::TestWithParam<std::string> {};

// Removed grains re-enter at the top, at rest, overlapping neither another grain nor a
// wall, with the same ids; the count and the total mass never change; the generation
// of each grows by exactly one when it re-enters (outlet closed: nothing else recycles).
TEST_P(GrainEdits, RemoveWithReenterKeepsCountMassAndIdsAndReentersWithoutOverlap) {
  const Scene s = test::small_hopper();
  auto sim = engine_on_pile(s, GetParam());
  const Snapshot before = snapshot_of(*sim);
  const std::size_t n = before.size();
  const auto ids = low_mid_high(before);
  sim->remove_grains(ids, RemoveMode::reenter);
  Snapshot snap = snapshot_of(*sim);
  ASSERT_EQ(snap.size(), n);
  EXPECT_EQ(sim->grain_count(), n);
  EXPECT_EQ(snap.id, before.id);
  EXPECT_EQ(snap.mass, before.mass);
  for (auto id : ids) {
    EXPECT_EQ(snap.active[id], 0) << "grain " << id << " still active after its removal";
    EXPECT_EQ(snap.generation[id], before.generation[id]) << "counted before it re-entered";
  }
  EXPECT_EQ(active_mass(snap), active_mass(before, ids));

  const auto walls = scene_walls(s, false);
  const double tol = placement_tolerance_m(GetParam(), s), H = s.hopper.height_m;
  Snapshot prev = snap;
  std::size_t reentered = 0;
  for (int k = 0; k < 2000 && reentered < ids.size(); ++k) {
    sim->advance(sim->time_step());
    sim->snapshot(snap);
    ASSERT_EQ(snap.id, before.id);
    ASSERT_EQ(total_mass(snap), total_mass(before));
    for (auto i : ids) {
      if (prev.active[i] || !snap.active[i]) continue;
      ++reentered;
      EXPECT_EQ(snap.generation[i], before.generation[i] + 1) << "grain " << i;
      EXPECT_GT(snap.y[i], H - 2 * s.max_diameter()) << "grain " << i << " did not re-enter at the top";
      EXPECT_EQ(snap.vx[i], 0);  // at rest
      EXPECT_EQ(snap.vy[i], 0);
      EXPECT_EQ(snap.omega[i], 0);
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i || !snap.active[j]) continue;
        const double d = std::hypot(snap.x[i] - snap.x[j], snap.y[i] - snap.y[j]);
        EXPECT_GE(d, snap.radius[i] + snap.radius[j] - tol) << "grain " << i << " re-entered on grain " << j;
      }
      for (const auto& w : walls) {
        const Point c = closest_point(w, snap.x[i], snap.y[i]);
        EXPECT_GE(std::hypot(snap.x[i] - c.x, snap.y[i] - c.y), snap.radius[i] - tol)
            << "grain " << i << " re-entered in a wall";
      }
    }
    prev = snap;
  }
  ASSERT_EQ(reentered, ids.size()) << "not every removed grain re-entered";
  for (std::size_t k = 0; k < n; ++k)
    EXPECT_EQ(snap.generation[k], before.generation[k] + (std::count(ids.begin(), ids.end(), k) ? 1u : 0u));
  EXPECT_EQ(snap.mass, before.mass);
  EXPECT_EQ(active_mass(snap), active_mass(before));
}

// Removed for good: the grains stay inactive (also with the outlet open, where others
// recycle), the active mass drops by exactly theirs, nothing else changes state.
TEST_P(GrainEdits, RemoveWithLeaveDropsExactlyTheirMassForGood) {
  const Scene s = test::small_hopper();
  auto sim = engine_on_pile(s, GetParam());
  const Snapshot before = snapshot_of(*sim);
  const auto ids = low_mid_high(before);
  double removed = 0;
  for (auto id : ids) removed += before.mass[id];
  sim->remove_grains(ids, RemoveMode::leave);
  Snapshot snap = snapshot_of(*sim);
  for (auto id : ids) EXPECT_EQ(snap.active[id], 0);
  for (std::size_t k = 0; k < snap.size(); ++k)
    if (!std::count(ids.begin(), ids.end(), k)) {
      EXPECT_EQ(snap.active[k], before.active[k]) << "grain " << k;
    }
  EXPECT_EQ(active_mass(snap), active_mass(before, ids));  // the same sum, term by term
  EXPECT_NEAR(active_mass(before) - active_mass(snap), removed, 1e-12 * active_mass(before));
  EXPECT_EQ(total_mass(snap), total_mass(before));  // still listed, with their mass

  sim->advance(0.01);  // closed: nothing re-enters, nothing else leaves
  sim->snapshot(snap);
  EXPECT_EQ(active_mass(snap), active_mass(before, ids));
  sim->set_outlet_open(true);
  std::uint64_t recycled = 0;
  for (int k = 0; k < 6; ++k) {  // the first grains are recycled after about 0.1 s
    sim->advance(0.02);
    sim->snapshot(snap);
    for (auto id : ids) {
      EXPECT_EQ(snap.active[id], 0) << "grain " << id << " came back at t " << snap.time_s;
      EXPECT_EQ(snap.generation[id], before.generation[id]);
    }
  }
  recycled = test::total_generation(snap) - test::total_generation(before);
  EXPECT_GT(recycled, 0u) << "nothing flowed: the open-outlet part checked nothing";
}

// A kick sets exactly the velocities asked for and touches no other grain. DEM: bit
// for bit; Box2D: within one float rounding of the scaled velocity (FLT_EPSILON/2).
TEST_P(GrainEdits, KickSetsExactlyTheVelocitiesAskedFor) {
  const Scene s = test::small_hopper();
  auto sim = engine_on_pile(s, GetParam());
  sim->set_outlet_open(true);
  sim->advance(0.02);  // moving grains
  const Snapshot before = snapshot_of(*sim);
  const auto ids = low_mid_high(before);
  std::vector<GrainKick> kicks;
  for (std::size_t q = 0; q < ids.size(); ++q)
    kicks.push_back({ids[q], 0.123 * double(q + 1), -0.0456 * double(q + 2), 7.89 - 5.0 * double(q)});
  sim->kick_grains(kicks);
  const Snapshot snap = snapshot_of(*sim);
  const bool dem = GetParam() == "dem";
  for (const auto& q : kicks) {
    ASSERT_TRUE(before.active[q.id]);
    if (dem) {
      EXPECT_EQ(snap.vx[q.id], q.vx);
      EXPECT_EQ(snap.vy[q.id], q.vy);
      EXPECT_EQ(snap.omega[q.id], q.omega);
    } else {
      EXPECT_NEAR(snap.vx[q.id], q.vx, FLT_EPSILON * std::abs(q.vx));
      EXPECT_NEAR(snap.vy[q.id], q.vy, FLT_EPSILON * std::abs(q.vy));
      EXPECT_NEAR(snap.omega[q.id], q.omega, FLT_EPSILON * std::abs(q.omega));
    }
    EXPECT_EQ(snap.x[q.id], before.x[q.id]);
    EXPECT_EQ(snap.y[q.id], before.y[q.id]);
  }
  for (std::size_t k = 0; k < snap.size(); ++k) {
    if (std::count(ids.begin(), ids.end(), k)) continue;
    EXPECT_EQ(snap.vx[k], before.vx[k]);
    EXPECT_EQ(snap.vy[k], before.vy[k]);
    EXPECT_EQ(snap.omega[k], before.omega[k]);
  }
}

// Unknown ids and inactive grains are ignored by both edits: a grain removed for good
// cannot be brought back by a removal with re-entry nor kicked; a grain removed twice
// (in one call and again while it waits) re-enters once.
TEST_P(GrainEdits, UnknownIdsAndInactiveGrainsAreIgnored) {
  const Scene s = test::small_hopper();
  auto sim = engine_on_pile(s, GetParam());
  const Snapshot before = snapshot_of(*sim);
  const auto n = std::uint32_t(before.size());
  const std::vector<std::uint32_t> unknown = {n, n + 7, 0xffffffffu};
  sim->remove_grains(unknown, RemoveMode::reenter);
  sim->remove_grains(unknown, RemoveMode::leave);
  const std::vector<GrainKick> unknown_kicks = {{n, 1, 1, 1}, {0xffffffffu, -1, 2, 3}};
  sim->kick_grains(unknown_kicks);
  Snapshot snap = snapshot_of(*sim);
  EXPECT_EQ(snap.size(), before.size());
  EXPECT_EQ(snap.x, before.x);
  EXPECT_EQ(snap.y, before.y);
  EXPECT_EQ(snap.vx, before.vx);
  EXPECT_EQ(snap.vy, before.vy);
  EXPECT_EQ(snap.omega, before.omega);
  EXPECT_EQ(snap.active, before.active);
  EXPECT_EQ(snap.generation, before.generation);

  const auto ids = low_mid_high(before);
  const std::uint32_t gone = ids[0], twice = ids[1];
  const std::vector<std::uint32_t> leave = {gone}, again = {twice, twice};
  sim->remove_grains(leave, RemoveMode::leave);
  const Snapshot left = snapshot_of(*sim);
  sim->remove_grains(leave, RemoveMode::reenter);  // inactive: ignored
  const std::vector<GrainKick> kick_gone = {{gone, 0.5, 0.5, 5}};
  sim->kick_grains(kick_gone);
  sim->remove_grains(again, RemoveMode::reenter);
  sim->remove_grains(again, RemoveMode::reenter);  // waiting: ignored
  sim->snapshot(snap);
  EXPECT_EQ(snap.vx[gone], left.vx[gone]);
  EXPECT_EQ(snap.vy[gone], left.vy[gone]);
  EXPECT_EQ(snap.omega[gone], left.omega[gone]);
  sim->advance(0.02);  // closed outlet: no recycling but the re-entry
  sim->snapshot(snap);
  EXPECT_EQ(snap.active[gone], 0);
  EXPECT_EQ(snap.generation[gone], before.generation[gone]);
  EXPECT_EQ(snap.active[twice], 1);
  EXPECT_EQ(snap.generation[twice], before.generation[twice] + 1);
  EXPECT_EQ(test::total_generation(snap), test::total_generation(before) + 1);
}

// The outlet-flow observer does not count a removed grain as outflow: removed above
// the outlet (closed, so nothing flows), told by on_edit, it counts nothing, while a
// counter not told counts each removed grain's mass once.
TEST_P(GrainEdits, OutletFlowDoesNotCountRemovedGrains) {
  const Scene s = test::small_hopper();
  auto sim = engine_on_pile(s, GetParam());
  OutletFlow told(s), not_told(s);
  Snapshot snap = snapshot_of(*sim);
  told.begin_phase(PhaseKind::open, snap), not_told.begin_phase(PhaseKind::open, snap);
  const double dt = s.run.sample_interval_s;
  auto sample = [&] {
    sim->advance(dt);
    sim->snapshot(snap);
    Actions ignored;
    const Sample smp{snap, PhaseKind::measure, dt, *sim, 0, 1};
    told.observe(smp, ignored), not_told.observe(smp, ignored);
  };
  sample();
  const auto ids = low_mid_high(snap);
  double removed = 0;
  for (auto id : ids) {
    ASSERT_GE(snap.y[id], s.hopper.baffle_height_m);
    removed += snap.mass[id];
  }
  const std::vector<std::uint32_t> reenter = {ids[0], ids[2]}, leave = {ids[1]};
  sim->remove_grains(reenter, RemoveMode::reenter);
  sim->remove_grains(leave, RemoveMode::leave);
  sim->snapshot(snap);
  told.on_edit(snap, ids);
  for (int k = 0; k < 4; ++k) sample();  // the two re-enter within the first
  Measurement m, c;
  told.write(m), not_told.write(c);
  EXPECT_EQ(m.series.at("flow_rate").values, std::vector<double>(5, 0.0));
  EXPECT_EQ(m.values.at("mass_out_kg"), 0.0);
  EXPECT_NEAR(c.values.at("mass_out_kg"), removed, 1e-12 * removed);  // the check can fail
}

// Every grain edit kind, checkpointed right after it (save_state) and resumed in a fresh
// engine (load_state). Both validators accept each state (a grain removed for good, inactive
// and not queued, used to be refused as corrupt), the loaded state saves to the same bytes,
// and the run goes on as the uninterrupted one: DEM bit for bit (state bytes); Box2D, whose
// contact cache is not in its state (box2d_engine.hpp), close to it, with the same grains
// active and the same generations.
TEST_P(GrainEdits, ResumeAfterEachEditKindContinuesAsTheWholeRun) {
  const std::string engine = GetParam();
  const Scene s = test::small_hopper();
  for (const char* kind : {"reenter", "leave", "kick", "reenter+leave+kick"}) {
    SCOPED_TRACE(kind);
    const std::string k = kind;
    auto whole = engine_on_pile(s, engine);
    whole->set_outlet_open(true);
    whole->advance(0.02);  // flowing
    const auto ids = low_mid_high(snapshot_of(*whole));
    const std::vector<std::uint32_t> first = {ids[0]}, second = {ids[1]};
    if (k == "reenter") whole->remove_grains(ids, RemoveMode::reenter);
    if (k == "leave") whole->remove_grains(ids, RemoveMode::leave);
    if (k == "kick") {
      const std::vector<GrainKick> kicks = {{ids[0], 0.1, 0.2, 5}, {ids[2], -0.1, -0.3, -5}};
      whole->kick_grains(kicks);
    }
    if (k == "reenter+leave+kick") {
      whole->remove_grains(first, RemoveMode::reenter);
      whole->remove_grains(second, RemoveMode::leave);
      const std::vector<GrainKick> kick = {{ids[2], 0.1, 0.2, 5}};
      whole->kick_grains(kick);
    }
    const std::string checkpoint = test::state_bytes(*whole);
    auto resumed = make_engine(s, engine, 1);
    std::istringstream in(checkpoint, std::ios::binary);
    ASSERT_NO_THROW(resumed->load_state(in)) << "the state after the edit was refused";
    EXPECT_EQ(test::state_bytes(*resumed), checkpoint);
    whole->advance(0.01), resumed->advance(0.01);  // the removed grains re-enter
    const Snapshot w = snapshot_of(*whole), r = snapshot_of(*resumed);
    EXPECT_EQ(r.active, w.active);
    EXPECT_EQ(r.generation, w.generation);
    if (k == "leave") {
      for (auto id : ids) EXPECT_EQ(r.active[id], 0) << "grain " << id << " came back after the resume";
    }
    if (engine == "dem") {
      EXPECT_EQ(test::state_bytes(*resumed), test::state_bytes(*whole));
    } else {
      double worst = 0;
      for (std::size_t i = 0; i < w.size(); ++i) worst = std::max(worst, std::hypot(r.x[i] - w.x[i], r.y[i] - w.y[i]));
      EXPECT_LT(worst, 0.2 * s.small_radius());  // as LoopActions.ResumedRightAfterAnEditEqualsTheWholeRun
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothEngines, GrainEdits, ::testing::Values("dem", "box2d"));

// A test observer: at its `at`-th sample (counted over the run's sampled phases, from
// the opening) it asks the loop for `ask`; it logs what it sees. Its sample count is
// its part of a checkpoint, so a resumed run does not ask again.
struct Log {
  std::vector<std::pair<PhaseKind, int>> phases;  // each phase begun and the samples seen in it
  int edits = 0;
  std::uint64_t open_step = 0;
};

class AskAt final : public Observer {
 public:
  AskAt(std::int64_t at, Actions ask, std::shared_ptr<Log> log) : at_(at), ask_(std::move(ask)), log_(std::move(log)) {}
  std::string name() const override { return "test_ask_at"; }
  void begin_phase(PhaseKind k, const Snapshot& snap) override {
    log_->phases.push_back({k, 0});
    if (k == PhaseKind::open) log_->open_step = snap.step;
  }
  void observe(const Sample& s, Actions& out) override {
    if (log_->phases.empty()) log_->phases.push_back({s.phase, 0});  // resumed inside a phase
    log_->phases.back().second++;
    if (++seen_ == at_) out = ask_;
  }
  void on_edit(const Snapshot&, std::span<const std::uint32_t>) override { ++log_->edits; }
  void save(std::ostream& o) const override { bin::put(o, seen_); }
  void load(std::istream& in) override { bin::get(in, seen_); }
  void write(Measurement&) const override {}

 private:
  std::int64_t at_, seen_ = 0;
  Actions ask_;
  std::shared_ptr<Log> log_;
};

RunOptions asking(const Scene& s, const std::string& engine, std::int64_t at, const Actions& ask,
                  std::shared_ptr<Log> log) {
  RunOptions o;
  o.pile_in = test::pile_for(s, engine);
  o.extra_observers = [=](const Scene&) {
    std::vector<std::unique_ptr<Observer>> v;
    v.push_back(std::make_unique<AskAt>(at, ask, log));
    return v;
  };
  return o;
}

using Phases = std::vector<std::pair<PhaseKind, int>>;

// The run loop's actions, in short samples (2 ms) from the pile: 3 transient samples,
// then 6 measured ones.
Scene short_samples() {
  return test::small_hopper({"run.sample_interval_s=0.002", "run.transient_s=0.006", "run.duration_s=0.012",
                             "run.block_count=2"});
}

class LoopActions : public ::testing::TestWithParam<std::string> {};

// insert_transient_s after measured sample 2: a transient of that length comes next
// (not measured), then the 4 measured samples left: the measured samples (t_s, the
// flow series) are as planned, 6, and the run is longer by the transient.
TEST_P(LoopActions, InsertTransientThenTheRestOfThePhase) {
  const Scene s = short_samples();
  auto sim = make_engine(s, GetParam(), 1);
  Actions ask;
  ask.insert_transient_s = 0.008;  // 4 samples
  auto log = std::make_shared<Log>();
  const RunOutcome r = run_scene(s, *sim, asking(s, GetParam(), 3 + 2, ask, log));
  EXPECT_EQ(log->phases, (Phases{{PhaseKind::open, 0},
                                 {PhaseKind::transient, 3},
                                 {PhaseKind::measure, 2},
                                 {PhaseKind::transient, 4},
                                 {PhaseKind::measure, 4}}));
  ASSERT_EQ(r.results.t_s.size(), 6u);
  EXPECT_EQ(test::flow_series(r).size(), 6u);
  const std::int64_t per_sample = std::llround(s.run.sample_interval_s / sim->time_step());
  EXPECT_EQ(std::int64_t(r.final_state.step - log->open_step), (3 + 6 + 4) * per_sample);
  const double sample_s = double(per_sample) * sim->time_step();
  for (std::size_t k = 1; k < 6; ++k)  // the inserted transient lies between samples 2 and 3
    EXPECT_NEAR(r.results.t_s[k] - r.results.t_s[k - 1], (k == 2 ? 5 : 1) * sample_s, 1e-9) << "sample " << k;
}

// stop_phase ends the phase it is asked in: in the transient, the measurement starts at
// once (all its samples); in the measurement, the run ends there.
TEST_P(LoopActions, StopPhaseEndsThePhase) {
  const Scene s = short_samples();
  Actions stop;
  stop.stop_phase = true;
  {
    auto sim = make_engine(s, GetParam(), 1);
    auto log = std::make_shared<Log>();
    const RunOutcome r = run_scene(s, *sim, asking(s, GetParam(), 1, stop, log));
    EXPECT_EQ(log->phases, (Phases{{PhaseKind::open, 0}, {PhaseKind::transient, 1}, {PhaseKind::measure, 6}}));
    EXPECT_EQ(r.results.t_s.size(), 6u);
    EXPECT_EQ(test::flow_series(r).size(), 6u);
  }
  {
    auto sim = make_engine(s, GetParam(), 1);
    auto log = std::make_shared<Log>();
    const RunOutcome r = run_scene(s, *sim, asking(s, GetParam(), 3 + 2, stop, log));
    EXPECT_EQ(log->phases, (Phases{{PhaseKind::open, 0}, {PhaseKind::transient, 3}, {PhaseKind::measure, 2}}));
    EXPECT_EQ(r.results.t_s.size(), 2u);
    EXPECT_EQ(test::flow_series(r).size(), 2u);
    const std::int64_t per_sample = std::llround(s.run.sample_interval_s / sim->time_step());
    EXPECT_EQ(std::int64_t(r.final_state.step - log->open_step), 5 * per_sample);
  }
}

// A run with an edit at the first measured sample (three grains near the outlet removed
// to re-enter, two kicked), checkpointed right after the edit (the only checkpoint: every
// 10.5 samples of 5 ms from the opening, 14 samples in all), resumed from that checkpoint
// while the first grains leave (about 60 ms after the opening): DEM is bit-identical to the uninterrupted run (state
// bytes and flow series); Box2D, whose contact cache is not in its state
// (box2d_engine.hpp), continues close to it.
TEST_P(LoopActions, ResumedRightAfterAnEditEqualsTheWholeRun) {
  const std::string engine = GetParam();
  const Scene s = test::small_hopper({"run.sample_interval_s=0.005", "run.transient_s=0.05",
                                      "run.duration_s=0.02", "run.block_count=2",
                                      "output.checkpoint_interval_s=0.0525"});
  Snapshot pile;
  {
    auto p = engine_on_pile(s, engine);
    p->snapshot(pile);
  }
  // Grains low above the outlet's middle third: in the flow at the first measured sample
  // (55 ms after the opening, while none has yet fallen to y = 0 and been recycled).
  std::vector<std::uint32_t> near;
  for (std::uint32_t k = 0; k < pile.size(); ++k)
    if (std::abs(pile.x[k] - 0.5 * s.hopper.width_m) < s.hopper.outlet_m / 6) near.push_back(k);
  std::sort(near.begin(), near.end(), [&](auto a, auto b) { return pile.y[a] < pile.y[b]; });
  ASSERT_GE(near.size(), 8u);
  Actions edit;
  edit.remove = {near[3], near[4], near[5]};
  edit.kick = {{near[6], 0.05, 0.3, 10}, {near[7], -0.05, 0.2, -10}};
  const std::string dir = tmpdir("edit_whole"), resumed_dir = tmpdir("edit_resumed");

  auto whole = make_engine(s, engine, 1);
  auto whole_log = std::make_shared<Log>();
  RunOptions opt = asking(s, engine, 11, edit, whole_log);
  opt.out_dir = dir;
  opt.write_snapshots = false;
  const RunOutcome rw = run_scene(s, *whole, opt);
  ASSERT_EQ(whole_log->edits, 1);
  // The edit took: nothing is recycled through the outlet this early but the removed grains.
  for (std::size_t k = 0; k < pile.size(); ++k)
    EXPECT_EQ(rw.final_state.generation[k], pile.generation[k] + (std::count(edit.remove.begin(), edit.remove.end(), k) ? 1u : 0u));
  const auto& flow = test::flow_series(rw);
  ASSERT_EQ(flow.size(), 4u);
  EXPECT_GT(flow[1] + flow[2] + flow[3], 0) << "no flow after the checkpoint: the flow series compare nothing";
  ASSERT_TRUE(std::filesystem::exists(dir + "/checkpoint.bin"));
  std::filesystem::copy_file(dir + "/checkpoint.bin", resumed_dir + "/checkpoint.bin");

  auto resumed = make_engine(s, engine, 1);
  auto resumed_log = std::make_shared<Log>();
  RunOptions again = asking(s, engine, 11, edit, resumed_log);
  again.out_dir = resumed_dir;
  again.write_snapshots = false;
  again.resume = true;
  const RunOutcome rr = run_scene(s, *resumed, again);
  // The checkpoint was the one right after the edit: samples 12 to 14 were left, no edit.
  EXPECT_EQ(resumed_log->phases, (Phases{{PhaseKind::measure, 3}}));
  EXPECT_EQ(resumed_log->edits, 0);
  EXPECT_EQ(rr.results.t_s, rw.results.t_s);
  ASSERT_EQ(test::flow_series(rr).size(), 4u);
  EXPECT_EQ(test::flow_series(rr)[0], test::flow_series(rw)[0]);  // measured before the checkpoint
  EXPECT_EQ(rr.final_state.generation, rw.final_state.generation);
  EXPECT_EQ(rr.final_state.active, rw.final_state.active);
  if (engine == "dem") {
    EXPECT_EQ(test::state_bytes(*resumed), test::state_bytes(*whole));
    EXPECT_EQ(test::flow_series(rr), test::flow_series(rw));
  } else {
    double worst = 0;
    for (std::size_t i = 0; i < rr.final_state.size(); ++i)
      worst = std::max(worst, std::hypot(rr.final_state.x[i] - rw.final_state.x[i],
                                         rr.final_state.y[i] - rw.final_state.y[i]));
    RecordProperty("box2d_resume_worst_m", std::to_string(worst));
    EXPECT_LT(worst, 0.2 * s.small_radius());  // as Box2dState.RoundTripRestoresGrainsQueueAndTime
  }
  std::filesystem::remove_all(dir), std::filesystem::remove_all(resumed_dir);
}

INSTANTIATE_TEST_SUITE_P(BothEngines, LoopActions, ::testing::Values("dem", "box2d"));

}  // namespace
