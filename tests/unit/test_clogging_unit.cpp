// Clogging bookkeeping on hand-made snapshots: the arch finder picks the lowest chain
// across the outlet; the observer's clock, rest test, transient, avalanche sizes (whole:
// the transient's grains included), retries and checkpoint round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/scene_reader.hpp"
#include "measure/clogging.hpp"

using namespace hopper;

namespace {

constexpr double mm = 1e-3;

// W = 24 mm, D = 5 mm (tips at x = 9.5 and 14.5 mm), Hb = 8 mm, d_S = 2 mm, monodisperse.
Scene outlet_scene() {
  Scene s = default_scene();
  s.source = "unit";
  s.hopper.width_m = 24 * mm, s.hopper.height_m = 60 * mm, s.hopper.baffle_height_m = 8 * mm;
  s.hopper.outlet_m = 5 * mm;
  s.grains.big_mass_fraction = 0;
  s.clog.interval_tau = 4;  // 4 x sqrt(2 mm / g*) = 0.103 s
  s.clog.unclog = Scene::Unclog::remove_arch;
  s.clog.transient_s = 0.03;
  return s;
}

struct Grain {
  double x_mm, y_mm;
  std::uint8_t species = 0;
};

Snapshot make_snapshot(const std::vector<Grain>& g, double t_s) {
  Snapshot s;
  s.resize(g.size());
  s.time_s = t_s;
  s.outlet_open = true;
  for (std::size_t k = 0; k < g.size(); ++k) {
    s.id[k] = std::uint32_t(k), s.x[k] = g[k].x_mm * mm, s.y[k] = g[k].y_mm * mm, s.species[k] = g[k].species;
    s.radius[k] = (g[k].species ? 1.2 : 1.0) * mm, s.mass[k] = 1e-4, s.active[k] = 1;
  }
  return s;
}

// A four-grain arch in exact contact: two on the baffle tips, two above the gap
// (links of length 2 mm: dx 1.4, dy 1.428 and dx 2).
std::vector<Grain> arch_grains() {
  const double dy = std::sqrt(4 - 1.4 * 1.4);
  return {{9.6, 9.0}, {11.0, 9.0 + dy}, {13.0, 9.0 + dy}, {14.4, 9.0}};
}

}  // namespace

TEST(FindArch, PicksTheLowestChainAcrossTheOutlet) {
  const Scene sc = outlet_scene();
  auto g = arch_grains();
  const double dy = std::sqrt(4 - 1.4 * 1.4);
  g.push_back({12.0, 9.0 + dy + 1.75});  // 4: on top of the two middle grains: a higher chain 0-1-4-2-3
  g.push_back({12.0, 4.0});              // 5: falling below the outlet
  g.push_back({3.0, 9.0});               // 6: on the left baffle, far from the tip
  g.push_back({7.6, 9.0});               // 7: on the left baffle, touching grain 0
  const auto ids = find_arch(make_snapshot(g, 0), OutletGeometry::of(sc));
  ASSERT_EQ(ids, (std::vector<std::uint32_t>{0, 1, 2, 3}));
  // Break a link (move grain 2 away): the chain through the top grain 4 is then the lowest.
  g[2].x_mm += 0.3;
  g[4] = {12.15, 9.0 + dy + std::sqrt(4 - 1.15 * 1.15)};  // touching grains 1 and 2
  const auto ids2 = find_arch(make_snapshot(g, 0), OutletGeometry::of(sc));
  ASSERT_EQ(ids2, (std::vector<std::uint32_t>{0, 1, 4, 2, 3}));
  EXPECT_EQ(ids2.front(), 0u);
  EXPECT_EQ(ids2.back(), 3u);
  EXPECT_NE(std::find(ids2.begin(), ids2.end(), 4u), ids2.end());
  // No chain spans the outlet once a tip grain is gone.
  g[3].y_mm = 30;
  EXPECT_TRUE(find_arch(make_snapshot(g, 0), OutletGeometry::of(sc)).empty());
}

namespace {
// A run as a sequence of snapshots: the arch grains, and a reservoir of grains high in the
// pile that leave one at a time (moved below Hb) when asked.
struct Script {
  Scene scene = outlet_scene();
  std::vector<Grain> g;
  std::vector<std::uint8_t> active;
  std::vector<std::uint32_t> generation;
  std::size_t next_out = 4;
  double t = 0;
  Script() {
    g = arch_grains();
    for (int k = 0; k < 40; ++k) g.push_back({2.0 + 0.5 * k, 40.0});
    active.assign(g.size(), 1), generation.assign(g.size(), 0);
  }
  Snapshot snap() const {
    Snapshot s = make_snapshot(g, t);
    for (std::size_t k = 0; k < g.size(); ++k) s.active[k] = active[k], s.generation[k] = generation[k];
    return s;
  }
  // One sample of 0.01 s in which `exits` reservoir grains leave.
  Actions step(Clogging& c, int exits, PhaseKind phase = PhaseKind::measure) {
    t += 0.01;
    for (int k = 0; k < exits; ++k) g[next_out++].y_mm = 2.0;
    Actions a;
    c.observe_snapshot(snap(), phase, a);
    return a;
  }
  // The loop's edit: removed grains wait inactive (the arch is gone).
  void remove(Clogging& c, const std::vector<std::uint32_t>& ids) {
    for (auto id : ids) active[id] = 0;
    c.on_edit(snap(), ids);
  }
  // The removed arch grains come back where they were (re-entered: a new generation).
  void restore_arch() {
    for (int k = 0; k < 4; ++k) active[k] = 1, ++generation[k];
  }
};
}  // namespace

TEST(Clogging, CountsWholeAvalanchesBetweenClogsTheTransientIncluded) {
  Script sc;
  Clogging c(sc.scene, "");
  c.begin_phase(PhaseKind::open, sc.snap());
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(sc.step(c, 1).remove.empty());  // 5 grains leave by t = 0.05
  // No exit: the clog is declared at the first sample >= 0.103 s after the last exit.
  Actions a;
  int waited = 0;
  while ((a = sc.step(c, 0)).remove.empty()) ASSERT_LT(++waited, 20);
  EXPECT_NEAR(sc.t, 0.16, 1e-9);
  EXPECT_EQ(a.remove, (std::vector<std::uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(a.remove_mode, RemoveMode::reenter);
  EXPECT_DOUBLE_EQ(a.insert_transient_s, 0.03);
  ASSERT_EQ(c.avalanches().size(), 1u);
  EXPECT_EQ(c.avalanches()[0].size, 5);
  EXPECT_FALSE(c.avalanches()[0].complete);  // from the opening
  EXPECT_EQ(c.avalanches()[0].arch_small, 4);
  ASSERT_EQ(c.arches().size(), 1u);
  EXPECT_NEAR(c.arches()[0].blocked_since_s, 0.05, 1e-9);
  sc.remove(c, a.remove);
  // Transient to t = 0.19: 2 grains leave in it, then 3: an avalanche of 5, 2 of them in the transient.
  sc.step(c, 1, PhaseKind::transient), sc.step(c, 1, PhaseKind::transient), sc.step(c, 0, PhaseKind::transient);
  for (int k = 0; k < 3; ++k) sc.step(c, 1);
  // Checkpoint in the middle of the cycle: a copy restored from it must behave identically.
  std::stringstream ck;
  c.save(ck);
  Clogging d(sc.scene, "");
  d.load(ck);
  // The arch re-forms (the grains came back); a grain near the outlet still moving delays the clog.
  sc.restore_arch();
  Script sc2 = sc;
  auto finish = [](Script& s, Clogging& obs) {
    std::vector<double> clog_times;
    for (int k = 0; k < 60; ++k) {
      Snapshot snap = s.snap();
      s.t += 0.01;
      snap.time_s = s.t;
      if (k < 14) snap.vx[1] = 0.05;  // 5 cm/s > 0.1 sqrt(g* d_S) = 7.8 mm/s until t = 0.36
      Actions act;
      obs.observe_snapshot(snap, PhaseKind::measure, act);
      if (!act.remove.empty() || !act.kick.empty()) clog_times.push_back(s.t);  // a removal, or a kick: no arch left
      if (!act.remove.empty()) s.remove(obs, act.remove);
    }
    return clog_times;
  };
  const auto times_c = finish(sc, c), times_d = finish(sc2, d);
  EXPECT_EQ(times_c, times_d);
  ASSERT_GE(times_c.size(), 1u);
  ASSERT_GE(c.arches().size(), 3u);  // later clogs: no arch left, nothing near the outlet to kick
  EXPECT_NEAR(times_c[0], 0.37, 1e-9);  // the clock says 0.33, the moving grain says 0.37
  ASSERT_EQ(c.avalanches().size(), 2u);
  const AvalancheRecord& b = c.avalanches()[1];
  EXPECT_TRUE(b.complete);
  EXPECT_EQ(b.size, 5);  // k = 2 in the transient + m = 3 after it
  EXPECT_EQ(b.transient_grains, 2);
  EXPECT_NEAR(b.start_s, 0.16, 1e-9);      // the unclogging action
  EXPECT_NEAR(b.flow_from_s, 0.19, 1e-9);  // the transient's end
  EXPECT_NEAR(b.end_s, 0.22, 1e-9);
  EXPECT_NEAR(b.mass_kg, 5e-4, 1e-15);
  EXPECT_NEAR(b.transient_mass_kg, 2e-4, 1e-15);
  // After the second removal nothing leaves (the arch grains stay removed, the reservoir
  // is not released): the next clog is a retry of a failed unclogging, not an avalanche.
  EXPECT_TRUE(c.arches()[2].retry);
  EXPECT_EQ(c.avalanches().size(), 2u);
  EXPECT_EQ(c.completed(), 1);
  Measurement m, md;
  c.write(m), d.write(md);
  EXPECT_EQ(m.extra.dump(), md.extra.dump());
  EXPECT_EQ(m.extra["avalanche_sizes"], nlohmann::json::array({5}));
  EXPECT_EQ(m.values["clogs"], 2);
  EXPECT_EQ(m.values["unclog_retries"], double(c.arches().size() - 2));
  EXPECT_EQ(m.values["avalanches"], 1);
  // Its record: the duration runs from the action, the flow rate only over the 3 grains
  // after the transient (3 x 1e-4 kg of m_S grains in 0.03 s: 100 m_S/s).
  const auto& rec = m.extra["avalanches"][1];
  EXPECT_EQ(rec["size"], 5);
  EXPECT_EQ(rec["transient_grains"], 2);
  EXPECT_NEAR(rec["duration_s"].get<double>(), 0.06, 1e-9);
  EXPECT_NEAR(rec["flow_rate_mS_per_s"].get<double>() * sc.scene.small_mass(), 3e-4 / 0.03, 1e-9);
  for (const auto& arch : m.extra["arches"]) {
    EXPECT_EQ(arch.size(), 4u);  // exactly t_s, end_s, grain_ids, species (hopper movie reads it)
    for (const char* k : {"t_s", "end_s", "grain_ids", "species"}) EXPECT_TRUE(arch.contains(k)) << k;
  }
}

TEST(Clogging, StopsAfterTheRequestedAvalanchesAndStaysClogged) {
  Script sc;
  sc.scene.clog.avalanches = 1;
  sc.scene.clog.transient_s = 0;
  Clogging c(sc.scene, "");
  c.begin_phase(PhaseKind::open, sc.snap());
  sc.step(c, 1);
  Actions a;
  while ((a = sc.step(c, 0)).remove.empty()) ASSERT_LT(sc.t, 1.0);
  sc.remove(c, a.remove);
  sc.restore_arch();
  for (int k = 0; k < 4; ++k) sc.step(c, 1);
  bool stopped = false;
  for (int k = 0; k < 20 && !stopped; ++k) {
    a = sc.step(c, 0);
    EXPECT_TRUE(a.remove.empty());  // the last clog is not undone
    stopped = a.stop_phase;
  }
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(c.clogged());
  EXPECT_EQ(c.completed(), 1);
  EXPECT_EQ(c.avalanches()[1].size, 4);
}

TEST(Clogging, DetectionOnlyEndsAClogWhenFlowResumesByItself) {
  Script sc;
  sc.scene.clog.unclog = Scene::Unclog::none;
  Clogging c(sc.scene, "");
  c.begin_phase(PhaseKind::open, sc.snap());
  sc.step(c, 2);
  Actions a;
  while (!c.clogged()) ASSERT_TRUE((a = sc.step(c, 0)).remove.empty() && a.kick.empty() && a.insert_transient_s == 0);
  for (int k = 0; k < 5; ++k) sc.step(c, 0);
  EXPECT_EQ(c.arches().size(), 1u);  // one clog, not one per sample
  const double clog_end = sc.t;
  sc.step(c, 1), sc.step(c, 1);
  EXPECT_FALSE(c.clogged());
  EXPECT_NEAR(c.arches()[0].end_s, clog_end, 1e-9);
  Measurement m;
  c.write(m);
  EXPECT_EQ(m.values["clogs"], 1);
  EXPECT_EQ(m.values["clogged_at_end"], 0);
  // The last avalanche (flowing at the end) is recorded, not complete.
  EXPECT_EQ(m.extra["avalanches"].back()["size"], 2);
  EXPECT_FALSE(m.extra["avalanches"].back()["complete"].get<bool>());
}

namespace {
// Opens, lets one grain out, waits for the first clog and removes its arch (the grains
// come back): the observer at the start of the second avalanche's transient (t = 0.12).
Actions first_clog_removed(Script& sc, Clogging& c) {
  c.begin_phase(PhaseKind::open, sc.snap());
  sc.step(c, 1);
  Actions a;
  while ((a = sc.step(c, 0)).remove.empty()) EXPECT_LT(sc.t, 1.0);
  sc.remove(c, a.remove);
  sc.restore_arch();
  return a;
}
}  // namespace

// Whole counting: an unclogging after which grains leave only in the transient, then a
// clog, is an avalanche of those grains (not one of size 0, and not a retry).
TEST(Clogging, AnAvalancheOfOnlyTransientGrainsHasTheirCount) {
  Script sc;
  Clogging c(sc.scene, "");
  first_clog_removed(sc, c);
  sc.step(c, 1, PhaseKind::unclog), sc.step(c, 1, PhaseKind::unclog);  // 2 grains in the 0.03 s transient
  const std::size_t clogs = c.arches().size();
  while (c.arches().size() == clogs) {
    sc.step(c, 0);
    ASSERT_LT(sc.t, 2.0);
  }
  EXPECT_FALSE(c.arches().back().retry);  // grains left (in the transient): the unclogging worked
  ASSERT_EQ(c.avalanches().size(), 2u);
  const AvalancheRecord& b = c.avalanches()[1];
  EXPECT_TRUE(b.complete);
  EXPECT_EQ(b.size, 2);
  EXPECT_EQ(b.transient_grains, 2);
  EXPECT_GT(b.duration_s(), 0);
  Measurement m;
  c.write(m);
  EXPECT_EQ(m.extra["avalanche_sizes"], nlohmann::json::array({2}));
  EXPECT_TRUE(std::isnan(m.extra["avalanches"][1]["flow_rate_mS_per_s"].get<double>()));  // none after the transient: null
  EXPECT_EQ(m.values["unclog_retries"], 0);
}

// An unclogging after which no grain at all leaves (not even in the transient) failed: the
// next clog is a retry, and no avalanche (of size 0 or any) is recorded; the avalanche
// after the next, successful, unclogging starts at that action.
TEST(Clogging, AnUncloggingWithNoExitIsARetryNotAnAvalanche) {
  Script sc;
  Clogging c(sc.scene, "");
  first_clog_removed(sc, c);
  Actions a;
  while ((a = sc.step(c, 0)).remove.empty()) ASSERT_LT(sc.t, 2.0);  // nothing leaves: clogs again
  ASSERT_EQ(c.arches().size(), 2u);
  EXPECT_TRUE(c.arches()[1].retry);
  EXPECT_EQ(c.avalanches().size(), 1u);  // only the first (from the opening)
  EXPECT_EQ(c.completed(), 0);
  const double retry_t = sc.t;
  sc.remove(c, a.remove);
  sc.restore_arch();
  sc.step(c, 0, PhaseKind::unclog), sc.step(c, 1, PhaseKind::unclog), sc.step(c, 0, PhaseKind::unclog);
  sc.step(c, 1), sc.step(c, 1);
  while ((a = sc.step(c, 0)).remove.empty()) ASSERT_LT(sc.t, 3.0);
  EXPECT_FALSE(c.arches()[2].retry);
  ASSERT_EQ(c.avalanches().size(), 2u);
  EXPECT_EQ(c.avalanches()[1].size, 3);
  EXPECT_EQ(c.avalanches()[1].transient_grains, 1);
  EXPECT_NEAR(c.avalanches()[1].start_s, retry_t, 1e-9);
  Measurement m;
  c.write(m);
  EXPECT_EQ(m.values["clogs"], 2);
  EXPECT_EQ(m.values["unclog_retries"], 1);
  EXPECT_EQ(m.extra["avalanche_sizes"], nlohmann::json::array({3}));
}

// A checkpoint from before whole counting (its sizes leave out the transient) is refused
// with a clear error, not read as whole sizes.
TEST(Clogging, RefusesTheStateOfAnOlderCheckpoint) {
  Script sc;
  Clogging c(sc.scene, "");
  first_clog_removed(sc, c);
  std::stringstream ck;
  c.save(ck);
  std::string blob = ck.str();
  blob[0] = 1;  // every older state began with the outlet counter's flag, 0 or 1
  std::istringstream old(blob);
  Clogging d(sc.scene, "");
  try {
    d.load(old);
    FAIL() << "an older clogging state was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("before whole avalanche counting"), std::string::npos) << e.what();
  }
}
