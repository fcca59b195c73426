// Clogging in whole runs of a small hopper (about 150 grains, W = 24 mm): an outlet of
// D/d = 2 clogs and its arch spans the gap; D/d = 8 flows; the unclogging actions restart
// the flow in both engines; a run killed in the middle of a clog cycle resumes
// bit-identically (DEM).
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/scene_reader.hpp"
#include "engine/dem_engine.hpp"
#include "measure/clogging.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {

std::string tmpdir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("hopper_test_clog_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);  // as the command's OutputFolder does
  return p.string();
}

// Monodisperse small hopper with an outlet of `d_over_ds` grain diameters.
Scene clog_scene(double d_over_ds, Scene::Unclog unclog = Scene::Unclog::none) {
  Scene s = test::small_hopper();
  s.grains.big_mass_fraction = 0;
  s.hopper.outlet_m = d_over_ds * s.grains.small_diameter_m;
  s.run.transient_s = 0.05, s.run.duration_s = 0.6;
  s.clog.interval_tau = 6;  // 0.15 s
  s.clog.unclog = unclog;
  s.clog.transient_s = 0.03;
  validate_scene(s);
  return s;
}

// One settled pile per engine, shared by every test (the outlet is not part of the fill).
const std::string& pile(const std::string& engine) {
  static std::map<std::string, std::string> piles;
  auto& p = piles[engine];
  if (p.empty()) {
    const Scene s = clog_scene(2);
    RunOptions o;
    o.out_dir = tmpdir("pile_" + engine);
    o.fill_only = true;
    auto e = make_engine(s, engine, 1);
    run_scene(s, *e, o);
    p = o.out_dir + "/pile.bin";
  }
  return p;
}

RunOutcome run(const Scene& s, const std::string& engine, const std::string& out = "") {
  RunOptions o;
  o.pile_in = pile(engine);
  o.pile_any_fill = true;  // the pile was poured with other [clog] settings (part of the fill hash)
  o.out_dir = out;
  o.write_snapshots = false;
  auto e = make_engine(s, engine, 1);
  return run_scene(s, *e, o);
}

const Measurement& clogging(const RunOutcome& r) { return r.results.measurements.at("clogging"); }

// The arch of a clog spans the outlet: its end grains touch the baffle tips, every grain
// lies between the tips (within a grain), and consecutive grains touch.
void expect_spans_outlet(const Scene& s, const Snapshot& snap, const std::vector<std::uint32_t>& ids) {
  ASSERT_GE(ids.size(), 2u);
  const auto g = OutletGeometry::of(s);
  const double d = s.grains.small_diameter_m, tol = kContactTolerance * d;
  const double reach = (kTipRegion + 0.5) * s.max_diameter();  // a grain on a tip region, radius included
  for (auto id : ids) {
    EXPECT_GT(snap.x[id], g.x_left_m - reach) << id;
    EXPECT_LT(snap.x[id], g.x_right_m + reach) << id;
    EXPECT_GT(snap.y[id], g.y_m - d) << id;
  }
  EXPECT_LT(std::hypot(snap.x[ids.front()] - g.x_left_m, snap.y[ids.front()] - g.y_m), reach);
  EXPECT_LT(std::hypot(snap.x[ids.back()] - g.x_right_m, snap.y[ids.back()] - g.y_m), reach);
  for (std::size_t k = 1; k < ids.size(); ++k) {
    const auto a = ids[k - 1], b = ids[k];
    EXPECT_LT(std::hypot(snap.x[a] - snap.x[b], snap.y[a] - snap.y[b]), snap.radius[a] + snap.radius[b] + tol);
  }
}

}  // namespace

// At D/d = 2 this pile's arch rests on the right on a buttress whose foot is 1.85 d from the
// tip: the reason kTipRegion is 3 d_max (at 1.5 no chain was found).
TEST(Clogging, NarrowOutletClogsAndTheArchSpansIt) {
  const Scene s = clog_scene(2);
  const std::string out = tmpdir("narrow");
  const RunOutcome r = run(s, "dem", out);
  const Measurement& m = clogging(r);
  ASSERT_GE(m.values.at("clogs"), 1);
  EXPECT_EQ(m.values.at("clogged_at_end"), 1);  // unclog none: it stays clogged
  // ... and the run ends at the clog instead of simulating a still pile to the end.
  EXPECT_NEAR(r.final_state.time_s, m.values.at("first_clog_s"), 0.011);
  EXPECT_LT(r.final_state.time_s, s.run.transient_s + s.run.duration_s - 0.1);
  // Reported as a clog, with its time, not as a steady flow of zero.
  EXPECT_GT(m.values.at("first_clog_s"), 0);
  const auto& arch = m.extra["arches"][0];
  const std::vector<std::uint32_t> ids = arch["grain_ids"];
  // The final state is the clog's state (nothing moves after it): the arch found then spans.
  expect_spans_outlet(s, r.final_state, ids);
  EXPECT_EQ(find_arch(r.final_state, OutletGeometry::of(s)), ids);
  // Its snapshot sidecar was written.
  EXPECT_TRUE(std::filesystem::exists(out + "/clogs/clog_0001.csv"));
}

TEST(Clogging, WideOutletFlowsWithoutClogs) {
  Scene s = clog_scene(8);
  s.run.duration_s = 0.3;
  const RunOutcome r = run(s, "dem");
  EXPECT_EQ(clogging(r).values.at("clogs"), 0);
  EXPECT_GT(r.results.value("outlet_flow", "mass_out_kg"), 0);
}

namespace {
// After the first clog, the unclogging action makes grains leave again; every avalanche
// after it is whole: at least one grain (none would be a retry), the transient's among them.
void expect_unclog_restarts_flow(const std::string& engine, Scene::Unclog how) {
  const Scene s = clog_scene(2, how);
  const RunOutcome r = run(s, engine);
  const Measurement& m = clogging(r);
  ASSERT_GE(m.values.at("clogs"), 1) << engine;
  std::int64_t after_first = 0;
  std::vector<std::int64_t> complete;
  const auto& av = m.extra["avalanches"];
  for (std::size_t k = 1; k < av.size(); ++k) {
    const auto size = av[k]["size"].get<std::int64_t>(), tr = av[k]["transient_grains"].get<std::int64_t>();
    after_first += size;
    EXPECT_GE(size, 1) << engine << ": avalanche " << k;
    EXPECT_LE(tr, size) << engine << ": avalanche " << k;
    EXPECT_LE(av[k]["transient_mass_kg"].get<double>(), av[k]["mass_kg"].get<double>()) << engine;
    if (av[k]["complete"].get<bool>()) complete.push_back(size);
  }
  EXPECT_GT(after_first, 0) << engine << ": no grain left after the unclogging action";
  EXPECT_GE(av.size(), 2u) << engine;
  EXPECT_EQ(m.extra["avalanche_sizes"].get<std::vector<std::int64_t>>(), complete) << engine;
}
}  // namespace

TEST(Clogging, RemovingTheArchRestartsTheFlow) { expect_unclog_restarts_flow("dem", Scene::Unclog::remove_arch); }
TEST(Clogging, KickRestartsTheFlow) { expect_unclog_restarts_flow("dem", Scene::Unclog::kick); }

TEST(Clogging, Box2dDetectsAClogAndRemovingTheArchRestartsTheFlow) {
  const Scene s = clog_scene(2);
  const RunOutcome r = run(s, "box2d");
  ASSERT_GE(clogging(r).values.at("clogs"), 1);
  expect_spans_outlet(s, r.final_state, clogging(r).extra["arches"][0]["grain_ids"]);
  expect_unclog_restarts_flow("box2d", Scene::Unclog::remove_arch);
}

namespace {
// The DEM engine, with a stop flag raised when simulated time reaches each of `at_s`: a
// kill at a chosen moment (the loop then checkpoints and throws Interrupted).
class StopAt final : public Simulator {
 public:
  StopAt(const Scene& s, std::vector<double> at_s, volatile std::sig_atomic_t* flag)
      : e_(s, 1), at_(std::move(at_s)), flag_(flag) {}
  std::string engine_name() const override { return e_.engine_name(); }
  void add_grains(std::span<const GrainSpec> g) override { e_.add_grains(g); }
  void remove_grains(std::span<const std::uint32_t> ids, RemoveMode m) override { e_.remove_grains(ids, m); }
  void kick_grains(std::span<const GrainKick> k) override { e_.kick_grains(k); }
  void set_outlet_open(bool o) override { e_.set_outlet_open(o); }
  void set_contact_material(double mu, double mu_w, double e) override { e_.set_contact_material(mu, mu_w, e); }
  void advance(double d) override {
    for (double t : at_)
      if (time() < t && time() + d > t) {
        e_.advance(t - time());
        *flag_ = 1;
        return;
      }
    e_.advance(d);
  }
  double time_step() const override { return e_.time_step(); }
  void snapshot(Snapshot& o) const override { e_.snapshot(o); }
  double time() const override { return e_.time(); }
  std::uint64_t step() const override { return e_.step(); }
  std::size_t grain_count() const override { return e_.grain_count(); }
  double max_grain_top() const override { return e_.max_grain_top(); }
  void save_state(std::ostream& o) const override { e_.save_state(o); }
  void load_state(std::istream& i) override { e_.load_state(i); }

 private:
  DemEngine e_;
  std::vector<double> at_;
  volatile std::sig_atomic_t* flag_;
};

}  // namespace

TEST(Clogging, ResumeInTheMiddleOfAClogCycleIsBitIdentical) {
  Scene s = clog_scene(2, Scene::Unclog::remove_arch);
  s.run.duration_s = 0.45;
  RunOptions whole_opt;
  whole_opt.pile_in = pile("dem");
  whole_opt.pile_any_fill = true;
  whole_opt.out_dir = tmpdir("resume_whole"), whole_opt.write_snapshots = false;  // the same sidecar names
  DemEngine whole(s, 1);
  const RunOutcome rw = run_scene(s, whole, whole_opt);
  const auto& arches = clogging(rw).extra["arches"];
  ASSERT_GE(arches.size(), 1u);
  // Kill while the no-outflow clock runs before the first clog, and inside the transient
  // after its unclogging (mid-sample both times).
  const double t_clog = arches[0]["t_s"], t_blocked = clogging(rw).extra["clog_events"][0]["blocked_since_s"];
  const std::vector<double> kills = {0.5 * (t_blocked + t_clog) + 0.0043, t_clog + 0.5 * s.clog.transient_s + 0.0021};
  const std::string dir = tmpdir("resume");
  volatile std::sig_atomic_t stop = 0;
  RunOptions opt;
  opt.out_dir = dir, opt.pile_in = pile("dem"), opt.stop = &stop, opt.write_snapshots = false;
  opt.pile_any_fill = true;
  int interruptions = 0;
  RunOutcome rr;
  for (bool first = true;; first = false) {
    opt.resume = !first;
    stop = 0;
    StopAt e(s, kills, &stop);
    try {
      rr = run_scene(s, e, opt);
      EXPECT_EQ(test::state_bytes(e), test::state_bytes(whole));
      break;
    } catch (const Interrupted&) {
      ASSERT_LT(++interruptions, 3);
    }
  }
  EXPECT_EQ(interruptions, 2);
  EXPECT_EQ(test::flow_series(rr), test::flow_series(rw));
  EXPECT_EQ(clogging(rr).extra.dump(), clogging(rw).extra.dump());
  EXPECT_EQ(clogging(rr).values, clogging(rw).values);
}
