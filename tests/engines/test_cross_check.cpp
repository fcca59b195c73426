// The cross-check of issue 3: the same small hopper through the same protocol and the same
// measurement code in both engines; the flow rates agree within a measured factor. Each
// engine starts from its own pile of the real pour (test::pile_for: seed 1's are shared
// with the other tests of this binary).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "engine/dem_engine.hpp"
#include "io/fields_io.hpp"
#include "measure/fields.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

TEST(CrossCheck, Box2dAndDemFlowRatesAgreeWithinTheDocumentedFactor) {
  Scene s = test::small_hopper();
  s.run.duration_s = 0.6;
  s.run.block_count = 6;
  double dem = 0, b2 = 0, dem_err = 0, b2_err = 0;
  for (std::uint64_t seed : {1, 2}) {
    s.seed = seed;
    auto d = make_engine(s, "dem", 1);
    auto b = make_engine(s, "box2d", 1);
    RunOptions od, ob;
    od.pile_in = test::pile_for(s, "dem");
    ob.pile_in = test::pile_for(s, "box2d");
    const auto rd = run_scene(s, *d, od);
    const auto rb = run_scene(s, *b, ob);
    EXPECT_EQ(rd.results.grains, rb.results.grains);  // same pour plan
    dem += rd.results.outlet_flow().mean / 2, b2 += rb.results.outlet_flow().mean / 2;
    const double ed = rd.results.outlet_flow().stderr_, eb = rb.results.outlet_flow().stderr_;
    dem_err += ed * ed / 4, b2_err += eb * eb / 4;
  }
  const double ratio = b2 / dem;
  fmt::print("small hopper flow rate: DEM {:.1f} +- {:.1f}, Box2D {:.1f} +- {:.1f} m_S/s, ratio {:.3f}\n", dem,
             std::sqrt(dem_err), b2, std::sqrt(b2_err), ratio);
  // Rigid, frictional disks drain at the same Beverloo scale: documented factor 0.7 to 1.4
  // (docs/box2d.md); measured ratios are within 0.85 to 1.15.
  EXPECT_GT(ratio, 0.7);
  EXPECT_LT(ratio, 1.4);
}

// The force map's per-grain scalar (issue 18, measure/fields.hpp) in both engines, on the
// settled pile of the small hopper (outlet closed, about 20 rows of grains): every buried
// grain has grain-grain contacts (DEM: overlapping pairs; Box2D: touching contacts, forces
// from impulses / dt), and the mean force per grain-grain contact grows with depth as a
// hydrostatic load does, linearly: in bands 4 d_S deep, band by band, and at k d_S below the
// surface between 0.4 k and 2 k m_S g* (measured 0.6-1.3 k in both engines; the Love-formula
// estimate <f> = (1 + K) (m / m_S) k / Z is 0.5-0.7 k for K = 0.5-1, Z = 3.5-4 and the
// mixture's mean mass 1.2 m_S; Janssen's saturation length W / (2 K mu_w) ~ 24 d_S exceeds
// the pile's ~18 d_S).
TEST(ForceScalar, BothEnginesSettledPileMeanContactForceGrowsWithDepth) {
  const Scene s = test::small_hopper();
  const double unit = s.small_mass() * s.gravity.effective(), d = s.grains.small_diameter_m;
  for (const std::string engine : {"dem", "box2d"}) {
    auto sim = make_engine(s, engine, 1);
    test::load_pile_of(s, *sim);
    sim->advance(0.002);  // contact forces of a fresh step (a loaded pile has no force pass yet)
    Snapshot g;
    sim->snapshot(g);
    double top = -1;
    for (std::size_t i = 0; i < g.size(); ++i)
      if (g.active[i]) top = std::max(top, g.y[i] + g.radius[i]);
    // Depth bands of 4 d_S from the surface: mean scalar and mean depth (in d_S).
    std::vector<double> f(8, 0), depth(8, 0), n(8, 0);
    std::uint64_t contacts = 0, buried = 0, bare = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (!g.active[i]) continue;
      ASSERT_LE(g.f_grain_sum[i], g.f_sum[i] * (1 + 1e-12) + 1e-300) << engine << " grain " << i;
      contacts += g.n_grain_contacts[i];
      const double k = (top - g.y[i]) / d;
      if (k > 3) ++buried, bare += g.n_grain_contacts[i] == 0;
      const std::size_t b = std::min<std::size_t>(7, std::size_t(k / 4));
      f[b] += grain_force_scalar(g, i, ForceScalar::mean_grain_contact) / unit, depth[b] += k, ++n[b];
    }
    EXPECT_EQ(contacts % 2, 0u) << engine << ": each contact counted by both grains";
    EXPECT_LT(double(bare), 0.05 * double(buried)) << engine << ": buried grains without a grain contact";
    std::string line;
    std::size_t last = 0;
    for (std::size_t b = 0; b < 8; ++b) {
      if (n[b] < 5) continue;
      f[b] /= n[b], depth[b] /= n[b], last = b;
      line += fmt::format(" {:.1f} d: {:.2f} ({:.2f} k);", depth[b], f[b], f[b] / depth[b]);
    }
    fmt::print("{}: mean grain-grain contact force / (m_S g*) by depth:{}\n", engine, line);
    ASSERT_GE(last, 3u);
    // Grows with depth: band by band (10 % slack for a pile of another build: Box2D's deepest
    // two bands differ by 9 % here), and the deepest band > 4 x the top one (measured 7-9 x).
    for (std::size_t b = 1; b <= last; ++b) EXPECT_GT(f[b], 0.9 * f[b - 1]) << engine << " band " << b;
    EXPECT_GT(f[last], 4 * f[0]) << engine;
    for (std::size_t b = 1; b <= last; ++b) {  // linear in depth, of the hydrostatic order
      EXPECT_GT(f[b] / depth[b], 0.4) << engine << " band " << b;
      EXPECT_LT(f[b] / depth[b], 2.0) << engine << " band " << b;
    }
  }
}

// Both engines through a short measured run: fields.bin's force map names its scalar, and the
// default (mean per grain-grain contact) never exceeds the sum over all contacts of the same
// run, cell by cell: per grain sum_all >= f_grain_sum >= f_grain_sum / n (and 0 <= sum_all
// without a grain contact), and the option does not change the trajectory (same build, pile
// and seed: the same grains in every sample), so the area weights are the same.
TEST(ForceScalar, BothEnginesWriteTheDefaultScalarBelowTheSumCellByCell) {
  namespace fs = std::filesystem;
  Scene s = test::small_hopper();
  s.run.transient_s = 0.02, s.run.duration_s = 0.04, s.run.block_count = 2;
  const fs::path dir = fs::path(HOPPER_BUILD_DIR) / fmt::format("test_force_scalar_{}", ::getpid());
  for (const std::string engine : {"dem", "box2d"}) {
    std::vector<FieldSet> maps;
    for (ForceScalar fsc : {ForceScalar::mean_grain_contact, ForceScalar::sum_all_contacts}) {
      s.measure.force_scalar = fsc;
      const fs::path out = dir / fmt::format("{}_{}", engine, force_scalar_name(fsc));
      fs::create_directories(out);
      auto sim = make_engine(s, engine, 1);
      RunOptions o;
      o.out_dir = out.string(), o.pile_in = test::pile_for(s, engine), o.write_snapshots = false;
      const auto r = run_scene(s, *sim, o);
      const Measurement& m = r.results.measurements.at("fields");
      EXPECT_EQ(field_force_scalar(m), force_scalar_name(fsc)) << engine;
      maps.push_back(read_field_set(m, out));
    }
    const auto k = std::size_t(std::find(maps[0].names.begin(), maps[0].names.end(), "force_mS_gstar") -
                               maps[0].names.begin());
    ASSERT_LT(k, maps[0].names.size());
    const auto &mean = maps[0].arrays[k], &sum = maps[1].arrays[k], &phi = maps[0].arrays[0];
    std::size_t bulk = 0;
    double ratio = 0, fmean = 0;
    for (std::size_t c = 0; c < mean.size(); ++c) {
      ASSERT_EQ(std::isfinite(mean[c]), std::isfinite(sum[c])) << engine << " cell " << c;
      if (!std::isfinite(mean[c])) continue;
      EXPECT_LE(mean[c], sum[c] * (1 + 1e-12)) << engine << " cell " << c;
      if (phi[c] > 0.75 && mean[c] > 0) ++bulk, ratio += sum[c] / mean[c], fmean += mean[c];
    }
    ASSERT_GT(bulk, 20u) << engine;
    fmt::print("{}: {} dense cells: mean-contact map {:.2f} m_S g*, sum map / mean map {:.2f}\n", engine, bulk,
               fmean / double(bulk), ratio / double(bulk));
    EXPECT_GT(ratio / double(bulk), 2.0) << engine << ": a dense grain has 3-4 contacts";
  }
  fs::remove_all(dir);
}
