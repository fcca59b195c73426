// The paper's measurements as observers (issue 8), driven with hand-made snapshots: the key
// area against the continuum relation of a uniform radial inflow, the exact sector sums, the
// grid fields and columns on uniform flows and single disks, mirror pooling, the critical
// height on profiles with a known crossing, and checkpoints that continue bit-identically.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "engine/dem_engine.hpp"
#include "io/fields_io.hpp"
#include "io/results_json.hpp"
#include "measure/bulk_packing.hpp"
#include "measure/columns.hpp"
#include "measure/fields.hpp"
#include "measure/key_area.hpp"
#include "measure/observers.hpp"
#include "tests/test_util.hpp"

using namespace hopper;

namespace {
constexpr double pi = std::numbers::pi;

// The paper's hopper: W 100 mm, H 450 mm, Hb 25 mm, D 30 mm; key area r_in 15, sigma 4 mm.
Scene paper_scene() {
  Scene s = default_scene();
  s.source = "test";
  s.output.snapshot_interval_s = 0;
  return s;
}

struct Grain {
  double x, y, vx, vy, r, f_sum = 0;
};

// Masses follow the scene's rule (rho pi r^2 T), so m_i / m_S = (r / r_S)^2.
Snapshot snapshot_of(const Scene& s, const std::vector<Grain>& g) {
  Snapshot snap;
  snap.resize(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    snap.id[i] = std::uint32_t(i), snap.active[i] = 1;
    snap.x[i] = g[i].x, snap.y[i] = g[i].y, snap.vx[i] = g[i].vx, snap.vy[i] = g[i].vy, snap.radius[i] = g[i].r;
    snap.mass[i] = s.small_mass() * (g[i].r / s.small_radius()) * (g[i].r / s.small_radius());
    snap.f_sum[i] = g[i].f_sum;
  }
  return snap;
}

// A square lattice of spacing a over [x0, x1] x [y0, y1], grains of radius r, velocity v(x, y).
template <class V>
std::vector<Grain> lattice(double x0, double x1, double y0, double y1, double a, double r, V v) {
  std::vector<Grain> g;
  for (double y = y0 + 0.5 * a; y < y1; y += a)
    for (double x = x0 + 0.5 * a; x < x1; x += a) {
      const auto [vx, vy] = v(x, y);
      g.push_back({x, y, vx, vy, r});
    }
  return g;
}

// An engine only to fill Sample::sim (these observers never ask it anything).
const Simulator& dummy_sim() {
  static const Scene s = test::free_scene({{0, 0, 0, 0, 0, 0.002}});
  static const DemEngine e(s, 1);
  return e;
}

void feed(Observer& o, const Snapshot& snap, PhaseKind k = PhaseKind::measure) {
  Actions act;
  o.observe(Sample{snap, k, 0.01, dummy_sim(), 0, 0}, act);
}

std::string written(const Observer& o) {
  Results r;
  Measurement m;
  o.write(m);
  r.measurements[o.name()] = m;
  return to_json(r)["measurements"].dump();
}
}  // namespace

// Uniform radial inflow at speed v through a lattice of density n = 1/a^2 (grains of m_S):
// Q = sum_i (A_i/A_g) v / sigma = v phi S_C / (A_g sigma) exactly, and in the continuum limit
// phi S_C / A_g -> n S_C, so Q -> n v pi (r_in + r_out)/2 (the number flux n v through the
// half circle at the mean radius: S_C / sigma = pi r_mean).
TEST(KeyArea, UniformRadialInflowGivesTheContinuumFlux) {
  const Scene s = paper_scene();
  KeyArea key(s);
  const double cx = 0.05, cy = 0.025, v = 0.07, a = 0.5e-3, r = 0.2e-3;
  const auto g = lattice(cx - 0.025, cx + 0.025, cy - 0.002, cy + 0.025, a, r, [&](double x, double y) {
    const double d = std::hypot(x - cx, y - cy);
    return std::pair{-v * (x - cx) / d, -v * (y - cy) / d};
  });
  Snapshot snap = snapshot_of(s, g);
  // Every grain of mass m_S, so Q counts grains per second.
  for (auto& m : snap.mass) m = s.small_mass();
  const KeyAreaSample k = key.measure(snap);
  const double sigma = key.r_out_m() - key.r_in_m(), r_mean = 0.5 * (key.r_in_m() + key.r_out_m());
  EXPECT_DOUBLE_EQ(key.area_m2(), 0.5 * pi * (0.019 * 0.019 - 0.015 * 0.015));
  // The exact relation for equal grains at one speed.
  EXPECT_NEAR(k.flow_rate, v * k.packing * key.area_m2() / (pi * r * r) / sigma, 1e-12 * k.flow_rate);
  EXPECT_NEAR(k.normal_velocity_m_s, v, 1e-12);
  // The lattice's packing pi r^2 / a^2 and the continuum flux, within the lattice's
  // discretization error at the annulus edges (a / sigma = 1/8, partial areas smooth it).
  EXPECT_NEAR(k.packing, pi * r * r / (a * a), 3e-3 * k.packing);
  const double n = 1 / (a * a);
  EXPECT_NEAR(k.flow_rate, n * v * pi * r_mean, 3e-3 * k.flow_rate);
  // Sectors: the q_k add up to Q, the phi_k average to phi, every sector moves at v.
  double q = 0, phi = 0;
  for (std::size_t j = 0; j < k.sector_flow_rate.size(); ++j) {
    q += k.sector_flow_rate[j], phi += k.sector_packing[j];
    EXPECT_NEAR(k.sector_velocity_m_s[j], v, 1e-12);
    EXPECT_NEAR(k.sector_packing[j], pi * r * r / (a * a), 0.03) << "sector " << j;
  }
  EXPECT_NEAR(q, k.flow_rate, 1e-12 * k.flow_rate);
  EXPECT_NEAR(phi / double(k.sector_packing.size()), k.packing, 1e-12);
  EXPECT_EQ(k.sector_packing.size(), 18u);
}

TEST(KeyArea, WeighsMassAndAreaAndIgnoresTangentialMotion) {
  const Scene s = paper_scene();
  KeyArea key(s);
  const double cx = 0.05, cy = 0.025, rb = 1.2e-3;
  // A big grain straddling the inner circle at theta = 60 deg, moving inwards at 0.1 m/s.
  const double th = pi / 3, d = 0.0152;
  const double x = cx + d * std::cos(th), y = cy + d * std::sin(th);
  Snapshot snap = snapshot_of(s, {{x, y, -0.1 * std::cos(th), -0.1 * std::sin(th), rb}});
  KeyAreaSample k = key.measure(snap);
  const double ai = k.packing * key.area_m2();
  EXPECT_GT(ai, 0);
  EXPECT_LT(ai, pi * rb * rb);
  const double m_ratio = (rb / s.small_radius()) * (rb / s.small_radius());
  EXPECT_NEAR(k.flow_rate, m_ratio * ai / (pi * rb * rb) * 0.1 / (key.r_out_m() - key.r_in_m()), 1e-12 * k.flow_rate);
  // Sector 6 of 18 spans [60, 70] deg: it holds half the grain's area (by symmetry, the grain
  // centred on its edge), sector 5 the other half.
  EXPECT_NEAR(k.sector_packing[5], k.sector_packing[6], 1e-9 * k.sector_packing[5]);
  // Tangential motion carries nothing through the arcs.
  snap.vx[0] = -std::sin(th) * 0.1, snap.vy[0] = std::cos(th) * 0.1;
  k = key.measure(snap);
  EXPECT_NEAR(k.flow_rate, 0, 1e-12);
  EXPECT_NEAR(k.normal_velocity_m_s, 0, 1e-15);
  // Inactive grains (in the recycling queue) and grains below the baffles do not count.
  snap.active[0] = 0;
  EXPECT_EQ(key.measure(snap).packing, 0);
  snap.active[0] = 1, snap.y[0] = cy - 2 * rb;
  EXPECT_EQ(key.measure(snap).packing, 0);
  EXPECT_TRUE(std::isnan(key.measure(snap).normal_velocity_m_s));
}

TEST(KeyArea, OnlyMeasuredSamplesEnterTheSeries) {
  const Scene s = paper_scene();
  KeyArea key(s);
  const Snapshot snap = snapshot_of(s, {{0.05, 0.025 + 0.017, 0, -0.1, 1e-3}});
  feed(key, snap, PhaseKind::transient);
  feed(key, snap), feed(key, snap);
  Measurement m;
  key.write(m);
  EXPECT_EQ(m.series.at("flow_rate").values.size(), 2u);
  EXPECT_NEAR(m.estimates.at("normal_velocity").mean, 0.1, 1e-12);
  EXPECT_EQ(m.profiles.at("flow_rate").x.size(), 18u);
  EXPECT_DOUBLE_EQ(m.profiles.at("flow_rate").x[0], 5.0);
  EXPECT_DOUBLE_EQ(m.extra.at("r_out_mm").get<double>(), 19.0);
}

TEST(Fields, SingleDiskInsideOneCell) {
  Scene s = paper_scene();
  s.measure.field_cell_m = 0.002;
  s.measure.force_scalar = ForceScalar::sum_all_contacts;  // f_sum as given
  Fields f(s, "");
  const double r = 0.8e-3, fs = 3.5 * s.small_mass() * s.gravity.effective();
  const Snapshot snap = snapshot_of(s, {{0.011, 0.031, 0.02, -0.03, r, fs}});  // cell (5, 15), centred
  feed(f, snap), feed(f, snap);
  const FieldArrays a = f.arrays();
  EXPECT_EQ(a.nx, 50);
  EXPECT_EQ(a.ny, 225);
  const std::size_t c = 15 * 50 + 5;
  EXPECT_NEAR(a.packing[c], pi * r * r / (0.002 * 0.002), 1e-12);
  EXPECT_NEAR(a.vx_m_s[c], 0.02, 1e-15);
  EXPECT_NEAR(a.vy_m_s[c], -0.03, 1e-15);
  EXPECT_NEAR(a.force_mS_gstar[c], 3.5, 1e-12);
  EXPECT_EQ(a.packing[c + 1], 0);
  EXPECT_TRUE(std::isnan(a.vy_m_s[c + 1]));
  EXPECT_TRUE(std::isnan(a.force_mS_gstar[c + 1]));
  double total = 0;
  for (double p : a.packing) total += p;
  EXPECT_NEAR(total, pi * r * r / (0.002 * 0.002), 1e-12);
}

// The force map's per-grain scalar (issue 18) on a real DEM contact set: a grain pressed by
// three grains with overlaps of 1, 2 and 3 um and by a wall (4 um), all at rest, so every force
// is the elastic Hertz force (4/3) E* sqrt(R*) dn^{3/2}, computed here from the formula. By
// default the map holds the mean of the three grain forces / (m_S g*) (the wall left out),
// with measure.force_scalar = "sum_all_contacts" the sum of all four.
TEST(Fields, ForceScalarIsTheMeanGrainContactForceByDefaultAndTheSumAsOption) {
  const double r = 1e-3, x = 0.051, y = 0.101;  // centre of the 2 mm cell (25, 50)
  const double d1 = 1e-6, d2 = 2e-6, d3 = 3e-6, dw = 4e-6;
  const std::vector<GrainInit> grains = {{x, y, 0, 0, 0, 2 * r},
                                         {x, y + 2 * r - d1, 0, 0, 0, 2 * r},    // above
                                         {x - (2 * r - d2), y, 0, 0, 0, 2 * r},  // left
                                         {x, y - (2 * r - d3), 0, 0, 0, 2 * r}};  // below
  const std::vector<Segment> walls = {{x + r - dw, y - 0.5e-3, x + r - dw, y + 0.5e-3}};  // right
  Scene s = test::free_scene(grains, walls, 9.81);
  DemEngine e(s, 1);
  e.compute_forces();
  Snapshot snap;
  e.snapshot(snap);
  const auto& m = s.material;
  const double e_star = m.youngs_modulus_pa / (2 * (1 - m.poisson_ratio * m.poisson_ratio));
  const double e_star_w = 1 / ((1 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus_pa +
                               (1 - m.wall_poisson_ratio * m.wall_poisson_ratio) / m.wall_youngs_modulus_pa);
  auto hertz = [](double es, double r_eff, double dn) { return 4.0 / 3.0 * es * std::sqrt(r_eff) * std::pow(dn, 1.5); };
  const double f1 = hertz(e_star, r / 2, d1), f2 = hertz(e_star, r / 2, d2), f3 = hertz(e_star, r / 2, d3);
  const double fw = hertz(e_star_w, r, dw);  // a wall contact: R* = R
  ASSERT_EQ(snap.n_grain_contacts[0], 3u);
  EXPECT_NEAR(snap.f_grain_sum[0], f1 + f2 + f3, 1e-8 * (f1 + f2 + f3));
  EXPECT_NEAR(snap.f_sum[0], f1 + f2 + f3 + fw, 1e-8 * (f1 + f2 + f3 + fw));
  for (std::size_t k = 1; k < 4; ++k) EXPECT_EQ(snap.n_grain_contacts[k], 1u) << k;
  EXPECT_NEAR(snap.f_grain_sum[3], f3, 1e-8 * f3);

  const double unit = s.small_mass() * s.gravity.effective();
  const double mean = (f1 + f2 + f3) / 3 / unit, sum = (f1 + f2 + f3 + fw) / unit;
  EXPECT_GT(sum, 1.5 * mean);  // the two scalars are far apart here
  for (std::size_t k = 1; k < 4; ++k) snap.active[k] = 0;  // the cell holds the pressed grain only
  for (ForceScalar fsc : {ForceScalar::mean_grain_contact, ForceScalar::sum_all_contacts}) {
    s.measure.force_scalar = fsc;
    Fields f(s, "");
    feed(f, snap);
    const double got = f.arrays().force_mS_gstar[50 * 50 + 25];
    const double want = fsc == ForceScalar::mean_grain_contact ? mean : sum;
    EXPECT_NEAR(got, want, 1e-8 * want) << force_scalar_name(fsc);
    Measurement out;
    f.write(out);
    EXPECT_EQ(out.extra.at("force_scalar").get<std::string>(), force_scalar_name(fsc));
    EXPECT_EQ(field_force_scalar(out), force_scalar_name(fsc));
  }
  EXPECT_EQ(default_scene().measure.force_scalar, ForceScalar::mean_grain_contact);
  // Results before issue 18 name no scalar: they summed every contact.
  EXPECT_EQ(field_force_scalar(Measurement{}), "sum_all_contacts");
}

// A grain touching only a wall carries no grain-grain force: 0 in the default scalar (it keeps
// its area weight, as in the packing and velocity maps), its wall force in the sum. A grain of
// a replayed dump (no per-contact forces: f_grain_sum NaN) gives NaN, not a made-up 0.
TEST(Fields, GrainWithoutGrainContactsCountsAsZero) {
  Scene s = paper_scene();
  const double unit = s.small_mass() * s.gravity.effective();
  Snapshot snap = snapshot_of(s, {{0.011, 0.031, 0, 0, 0.8e-3, 7 * unit}, {0.015, 0.031, 0, 0, 0.8e-3, 9 * unit}});
  snap.f_grain_sum[1] = 6 * unit, snap.n_grain_contacts[1] = 2;
  Fields mean(s, "");
  feed(mean, snap);
  EXPECT_EQ(mean.arrays().force_mS_gstar[15 * 50 + 5], 0.0);
  EXPECT_NEAR(mean.arrays().force_mS_gstar[15 * 50 + 7], 3.0, 1e-12);
  s.measure.force_scalar = ForceScalar::sum_all_contacts;
  Fields sum(s, "");
  feed(sum, snap);
  EXPECT_NEAR(sum.arrays().force_mS_gstar[15 * 50 + 5], 7.0, 1e-12);
  EXPECT_NEAR(sum.arrays().force_mS_gstar[15 * 50 + 7], 9.0, 1e-12);
  snap.f_grain_sum[0] = NAN;
  EXPECT_TRUE(std::isnan(grain_force_scalar(snap, 0, ForceScalar::mean_grain_contact)));
  EXPECT_NEAR(grain_force_scalar(snap, 0, ForceScalar::sum_all_contacts), 7 * unit, 1e-15);
}

TEST(Fields, DiskAcrossCellsSharesItsAreaExactly) {
  Scene s = paper_scene();
  Fields f(s, "");
  const double r = 1.0e-3;
  feed(f, snapshot_of(s, {{0.010, 0.030, 0, 0.01, r}}));  // on a grid corner: a quarter in each of 4 cells
  const FieldArrays a = f.arrays();
  for (std::size_t c : {14 * 50 + 4, 14 * 50 + 5, 15 * 50 + 4, 15 * 50 + 5})
    EXPECT_NEAR(a.packing[c], 0.25 * pi * r * r / 4e-6, 1e-12) << c;
}

TEST(Fields, BlockErrorsOfPackingAndVelocity) {
  Scene s = paper_scene();
  s.run.block_count = 2, s.run.duration_s = 0.04, s.run.sample_interval_s = 0.01;  // 4 samples, 2 blocks
  Fields f(s, "");
  const double r = 0.8e-3, p0 = pi * r * r / 4e-6;
  const Snapshot with = snapshot_of(s, {{0.011, 0.031, 0, -0.02, r}});
  const Snapshot slow = snapshot_of(s, {{0.011, 0.031, 0, -0.01, r}});
  const Snapshot without = snapshot_of(s, {{0.031, 0.031, 0, 0, r}});
  feed(f, with), feed(f, with), feed(f, without), feed(f, slow);
  const FieldArrays a = f.arrays();
  const std::size_t c = 15 * 50 + 5;
  // Block means of packing: p0 and p0/2; of v_y: -0.02 and -0.01.
  EXPECT_NEAR(a.packing[c], 0.75 * p0, 1e-12);
  EXPECT_NEAR(a.packing_stderr[c], 0.25 * p0, 1e-12);  // sd / sqrt(2) of two block means
  EXPECT_NEAR(a.vy_stderr_m_s[c], 0.005, 1e-12);
  EXPECT_NEAR(a.vy_m_s[c], (2 * -0.02 - 0.01) / 3, 1e-12);  // area-weighted over time
}

TEST(FieldsAndColumns, UniformVerticalVelocityEverywhere) {
  Scene s = paper_scene();
  const double u = -0.045;
  const auto g = lattice(0, 0.1, 0.025, 0.2, 2.2e-3, 1e-3, [&](double, double) { return std::pair{0.0, u}; });
  const Snapshot snap = snapshot_of(s, g);
  Fields f(s, "");
  Columns col(s);
  feed(f, snap), feed(col, snap);
  const FieldArrays a = f.arrays();
  int covered = 0;
  for (std::size_t c = 0; c < a.vy_m_s.size(); ++c)
    if (std::isfinite(a.vy_m_s[c])) {
      EXPECT_NEAR(a.vy_m_s[c], u, 1e-14);
      EXPECT_NEAR(a.vx_m_s[c], 0, 1e-14);
      ++covered;
    }
  EXPECT_GT(covered, 2000);
  Measurement m;
  col.write(m);
  for (const char* name : {"vy_A", "vy_B", "vy_C", "vy_D", "vy_E"}) {
    const Profile& p = m.profiles.at(name);
    ASSERT_EQ(p.mean.size(), 30u) << name;
    EXPECT_DOUBLE_EQ(p.x[0], 2.5);
    for (double v : p.mean) EXPECT_NEAR(v, u, 1e-14) << name;
  }
  // No difference between B and E anywhere: mass flow down to the baffles.
  EXPECT_EQ(m.values.at("critical_height_mm"), 0);
  EXPECT_EQ(m.extra.at("critical_height_kind"), "uniform");
  EXPECT_TRUE(m.extra.at("skipped").empty());
}

TEST(Columns, MirrorPairsArePooled) {
  const Scene s = paper_scene();
  Columns col(s);
  // Columns B at 30 mm from the axis x = 50 mm: strips [17.5, 22.5] and [77.5, 82.5] mm.
  // Equal disks at mirrored places, v_y = -1 on the left and -3 on the right.
  const double y = 0.025 + 0.0125, r = 1e-3;
  const Snapshot snap = snapshot_of(s, {{0.0195, y, 0, -1, r}, {0.0805, y, 0, -3, r}});
  const std::vector<double> v = col.measure(snap);
  const int cells = col.cells();
  EXPECT_NEAR(v[std::size_t(1 * cells + 2)], -2, 1e-14);  // B, cell [10, 15] mm above the baffles
  EXPECT_TRUE(std::isnan(v[std::size_t(1 * cells + 3)]));
  EXPECT_TRUE(std::isnan(v[std::size_t(4 * cells + 2)]));  // nothing in E
}

TEST(Columns, SkipsWhatDoesNotFitTheDefaultScene) {
  const Scene s = read_scene(std::string(HOPPER_SOURCE_DIR) + "/data/scenes/default.toml");
  Columns col(s);
  for (int c : {0, 1, 2}) EXPECT_FALSE(col.used(c)) << c;
  for (int c : {3, 4}) EXPECT_TRUE(col.used(c)) << c;
  EXPECT_EQ(col.cells(), 22);  // H 120 mm, Hb 10 mm: 22 cells of 5 mm fit below the top
  Measurement m;
  col.write(m);
  EXPECT_EQ(m.extra.at("skipped").size(), 4u);  // A, B, C and the cells above the top
  EXPECT_TRUE(std::isnan(m.values.at("critical_height_mm")));
  EXPECT_EQ(m.extra.at("critical_height_kind"), "none");
  EXPECT_EQ(m.extra.at("critical_height_note"), "needs columns B and E inside the hopper");
}

// v_B = -1 everywhere; v_E = -(1 + k (H0 - h)) below H0: g = 0.9 k (H0 - h) - 0.1 is linear
// there, so the interpolated crossing is exact: H0 - h = 0.1 / (0.9 k).
TEST(CriticalHeight, LinearProfileCrossing) {
  std::vector<double> h, ve, vb;
  const double k = 0.01, h0 = 100;
  for (int j = 0; j < 30; ++j) {
    h.push_back(2.5 + 5 * j), vb.push_back(-1);
    ve.push_back(-(1 + k * std::max(0.0, h0 - h.back())));
  }
  const CriticalHeight c = critical_height(h, ve, vb, 0.1);
  EXPECT_NEAR(c.height, h0 - 0.1 / (0.9 * k), 1e-9);
  EXPECT_FALSE(c.at_top);
  // NaN cells (no grains) are skipped in the scan.
  ve[29] = NAN, ve[28] = NAN;
  EXPECT_NEAR(critical_height(h, ve, vb, 0.1).height, h0 - 0.1 / (0.9 * k), 1e-9);
  // Already different at the top: a lower bound at the top cell centre.
  const CriticalHeight top = critical_height(h, std::vector<double>(30, -2.0), vb, 0.1);
  EXPECT_DOUBLE_EQ(top.height, 147.5);
  EXPECT_TRUE(top.at_top);
  // Within the threshold everywhere: 0; nothing finite: NaN.
  EXPECT_EQ(critical_height(h, std::vector<double>(30, -1.05), vb, 0.1).height, 0);
  EXPECT_TRUE(std::isnan(critical_height(h, std::vector<double>(30, NAN), vb, 0.1).height));
}

// The funnel depth H_f (issue 20): for a deficit d0 exp(-h / L) it is d0 L (1 - e^(-top/L))
// up to the trapezoid's (dh / L)^2 / 12, whatever the threshold; H_c moves by L per factor e
// of the threshold. Zero-mean noise of +-0.02 in the deficit leaves H_f within 1 mm (it
// averages out of the integral) but moves H_c at t = 0.05 up by more than 1 mm, twice as
// far (it is the first cell from the top to cross).
TEST(FunnelDepth, ExponentialDeficitGivesD0LWhateverTheThreshold) {
  std::vector<double> h, ve, vb, noisy;
  const double d0 = 0.8, l = 20;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> noise(-0.02, 0.02);
  for (int j = 0; j < 30; ++j) {
    h.push_back(2.5 + 5 * j), ve.push_back(-0.2);
    const double d = d0 * std::exp(-h.back() / l);
    vb.push_back(-0.2 * (1 - d));
    noisy.push_back(-0.2 * (1 - d - noise(rng)));
  }
  const double exact = d0 * l * (std::exp(-2.5 / l) - std::exp(-147.5 / l));
  EXPECT_NEAR(funnel_depth(h, ve, vb), exact, 0.01 * exact);  // (5 / 20)^2 / 12 = 0.5 %
  EXPECT_NEAR(critical_height(h, ve, vb, 0.05).height - critical_height(h, ve, vb, 0.05 * std::exp(1.0)).height, l,
              0.05 * l);
  // Random noise of +-0.02 (sd 0.0115) in 30 cells of 5 mm moves the integral by about
  // 5 mm x 0.0115 x sqrt(30) = 0.3 mm: 1 mm is 3 sd.
  const double hf_shift = funnel_depth(h, ve, noisy) - funnel_depth(h, ve, vb);
  const double hc_shift = critical_height(h, ve, noisy, 0.05).height - critical_height(h, ve, vb, 0.05).height;
  EXPECT_LT(std::abs(hf_shift), 1.0);
  EXPECT_GT(hc_shift, 1.0);  // up: the scan stops at the first cell the noise lifts over t
  EXPECT_GT(hc_shift, 2 * std::abs(hf_shift)) << hf_shift;
  // Cells without grains are skipped; fewer than two usable cells give NaN; B as fast as E: 0.
  std::vector<double> holes = ve;
  holes[3] = NAN, holes[17] = NAN;
  EXPECT_NEAR(funnel_depth(h, holes, vb), exact, 0.02 * exact);
  EXPECT_TRUE(std::isnan(funnel_depth({2.5}, {-0.2}, {-0.1})));
  EXPECT_DOUBLE_EQ(funnel_depth(h, ve, ve), 0.0);
}

TEST(Columns, CriticalHeightAndItsBlockError) {
  Scene s = paper_scene();
  s.run.block_count = 4;
  Columns col(s);
  // Synthetic flows: E at x = 50 mm, B at 20 and 80 mm; B at -0.03 m/s everywhere, E faster
  // below a crossing height that moves between samples (so the blocks disagree).
  const double hb = 0.025, r = 1e-3;
  std::vector<double> crossing;
  for (int t = 0; t < 8; ++t) {
    const double h_t = 0.060 + 0.005 * (t % 4);  // m above the baffles
    std::vector<Grain> g;
    for (int j = 0; j < 30; ++j) {
      const double y = hb + 0.0025 + 0.005 * j, h = y - hb;
      g.push_back({0.020, y, 0, -0.03, r}), g.push_back({0.080, y, 0, -0.03, r});
      g.push_back({0.050, y, 0, h < h_t ? -0.03 - 0.5 * (h_t - h) : -0.03, r});
    }
    feed(col, snapshot_of(s, g));
  }
  Measurement m;
  col.write(m);
  const double hc = m.values.at("critical_height_mm"), err = m.values.at("critical_height_err_mm");
  // The threshold 0.1 |v_E| is met within a cell of each sample's crossing (v_E rises 2.5 mm/s per mm).
  EXPECT_GT(hc, 57.5);
  EXPECT_LT(hc, 62.5);  // the mean profile crosses between these cell centres
  EXPECT_GT(err, 0);
  EXPECT_TRUE(std::isfinite(err));
  EXPECT_EQ(m.extra.at("critical_height_kind"), "crossing");
  EXPECT_FALSE(m.extra.contains("critical_height_note"));
  EXPECT_NEAR(m.profiles.at("vy_B").mean[10], -0.03, 1e-14);
  // H_f of the mean profiles. One sample's deficit below its h_t is u / (0.03 + u) with
  // u = 0.5 (h_t - h) (m/s; h in m), whose integral over 0..h_t is h_t - 0.06 ln(1 + h_t / 0.06):
  // 18.4 mm at h_t = 60 mm, 26.3 at 75; the mean profile's lies between (the cells add at most
  // half a cell, 2.5 mm x the deficit at the bottom, 0.35).
  const double hf = m.values.at("funnel_depth_mm"), hf_err = m.values.at("funnel_depth_err_mm");
  const auto exact = [](double ht) { return 1e3 * (ht - 0.06 * std::log(1 + ht / 0.06)); };
  EXPECT_GT(hf, exact(0.060) - 1.0);
  EXPECT_LT(hf, exact(0.075) + 1.0);
  EXPECT_GT(hf_err, 0);
  EXPECT_EQ(m.extra.at("funnel_depth_kind"), "integral");
  EXPECT_DOUBLE_EQ(hf, funnel_depth(m.profiles.at("vy_E").x, m.profiles.at("vy_E").mean, m.profiles.at("vy_B").mean));
}

// E and B differ up to the top cell (issue 23): the results carry a lower bound, kind and
// reason, and no error bar (every block at the top gave "+- 0", read as exact).
TEST(Columns, CriticalHeightAtTheTopIsALowerBoundWithoutErrorBar) {
  Scene s = paper_scene();
  s.run.block_count = 4;
  Columns col(s);
  const double hb = 0.025, r = 1e-3;
  for (int t = 0; t < 8; ++t) {
    std::vector<Grain> g;
    for (int j = 0; j < 30; ++j) {
      const double y = hb + 0.0025 + 0.005 * j;
      g.push_back({0.020, y, 0, -0.03, r}), g.push_back({0.080, y, 0, -0.03, r});
      g.push_back({0.050, y, 0, -0.3, r});  // E 10x faster than B at every height
    }
    feed(col, snapshot_of(s, g));
  }
  Measurement m;
  col.write(m);
  EXPECT_DOUBLE_EQ(m.values.at("critical_height_mm"), 147.5);
  EXPECT_TRUE(std::isnan(m.values.at("critical_height_err_mm")));
  EXPECT_EQ(m.extra.at("critical_height_kind"), "lower_bound");
  EXPECT_TRUE(m.extra.at("critical_height_at_top").get<bool>());
  EXPECT_NE(m.extra.at("critical_height_note").get<std::string>().find("H_c >= 147.5 mm"), std::string::npos);
}

namespace {
// A sequence of jittered snapshots near the outlet, moving down.
std::vector<Snapshot> flowing_snapshots(const Scene& s, int count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Snapshot> out;
  for (int t = 0; t < count; ++t) {
    auto g = lattice(0, 0.1, 0.02, 0.2, 2.3e-3, 1e-3, [&](double, double) { return std::pair{0.0, -0.05}; });
    for (auto& gr : g) gr.x += 1e-4 * u(rng), gr.y += 1e-4 * u(rng), gr.vx = 0.01 * u(rng), gr.vy += 0.01 * u(rng),
                       gr.r *= 1 + 0.1 * (u(rng) > 0), gr.f_sum = 1e-3 * (1 + u(rng));
    out.push_back(snapshot_of(s, g));
  }
  return out;
}
}  // namespace

TEST(Observers, CheckpointThenContinueIsBitIdentical) {
  Scene s = paper_scene();
  s.run.duration_s = 0.12, s.run.block_count = 3;
  const auto snaps = flowing_snapshots(s, 12);
  auto all = make_observers(s, ""), first = make_observers(s, ""), second = make_observers(s, "");
  ASSERT_EQ(all.size(), 7u);  // outlet flow, bulk packing, key area, fields, columns, kinetic energy, clogging
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i]->name() == "kinetic_energy") continue;  // asks the engine, not the snapshot
    all[i]->begin_phase(PhaseKind::open, snaps[0]), first[i]->begin_phase(PhaseKind::open, snaps[0]);
    for (const auto& sn : snaps) feed(*all[i], sn);
    for (int t = 0; t < 5; ++t) feed(*first[i], snaps[std::size_t(t)]);
    std::stringstream ck;
    first[i]->save(ck);
    second[i]->load(ck);
    for (std::size_t t = 5; t < snaps.size(); ++t) feed(*second[i], snaps[t]);
    EXPECT_EQ(written(*all[i]), written(*second[i])) << all[i]->name();
  }
}

TEST(Observers, TheMeasureSectionTurnsThemOff) {
  Scene s = paper_scene();
  s.measure.key_area = s.measure.fields = s.measure.columns = false;
  std::vector<std::string> names;
  for (const auto& o : make_observers(s, "")) names.push_back(o->name());
  EXPECT_EQ(names, (std::vector<std::string>{"outlet_flow", "bulk_packing", "kinetic_energy", "clogging"}));
  s.clog.detect = false;  // [clog] detect = false: no clogging observer either
  names.clear();
  for (const auto& o : make_observers(s, "")) names.push_back(o->name());
  EXPECT_EQ(names, (std::vector<std::string>{"outlet_flow", "bulk_packing", "kinetic_energy"}));
}

TEST(BulkPacking, SubBoxSpreadOfAUniformLattice) {
  Scene s = paper_scene();
  BulkPacking b(s);
  // A square lattice fills the hopper up to 200 mm: every sub-box whose sides are whole
  // multiples of the spacing holds the same packing; in general the spread is small.
  const auto g = lattice(0, 0.1, 0.025, 0.2, 2.5e-3, 1e-3, [&](double, double) { return std::pair{0.0, 0.0}; });
  b.end_phase(PhaseKind::settle, snapshot_of(s, g));
  Measurement m;
  b.write(m);
  EXPECT_NEAR(m.values.at("packing_fraction"), pi * 1e-6 / 6.25e-6, 0.01);
  EXPECT_LT(m.values.at("packing_fraction_err"), 0.01);
  EXPECT_TRUE(std::isfinite(m.values.at("packing_fraction_err")));
}

// With measure.structure the fields carry psi6_local (physics.md §6.10): in [0, 1] where a
// centre was, NaN elsewhere, and its sums survive a checkpoint bit for bit.
TEST(Fields, Psi6ArrayWithStructureAndItsCheckpoint) {
  Scene s = paper_scene();
  s.run.duration_s = 0.12, s.run.block_count = 3;
  s.measure.structure = true;
  const auto snaps = flowing_snapshots(s, 12);
  Fields all(s, ""), first(s, ""), second(s, "");
  for (const auto& sn : snaps) feed(all, sn);
  for (int t = 0; t < 5; ++t) feed(first, snaps[std::size_t(t)]);
  std::stringstream ck;
  first.save(ck);
  second.load(ck);
  for (std::size_t t = 5; t < snaps.size(); ++t) feed(second, snaps[t]);
  const FieldArrays a = all.arrays(), b = second.arrays();
  ASSERT_EQ(a.psi6_local.size(), a.packing.size());
  std::size_t filled = 0;
  for (std::size_t c = 0; c < a.psi6_local.size(); ++c) {
    EXPECT_EQ(std::isnan(a.psi6_local[c]), std::isnan(b.psi6_local[c])) << c;
    if (std::isnan(a.psi6_local[c])) continue;
    ++filled;
    EXPECT_EQ(a.psi6_local[c], b.psi6_local[c]) << c;
    EXPECT_GE(a.psi6_local[c], 0.0);
    EXPECT_LE(a.psi6_local[c], 1.0 + 1e-12);
  }
  EXPECT_GT(filled, 0u);
  s.measure.structure = false;  // without it: no array, and the checkpoint part of before
  Fields plain(s, "");
  EXPECT_TRUE(plain.arrays().psi6_local.empty());
  std::stringstream p_ck;
  for (int t = 0; t < 5; ++t) feed(plain, snaps[std::size_t(t)]);
  plain.save(p_ck);
  EXPECT_LT(p_ck.str().size(), ck.str().size());
}
