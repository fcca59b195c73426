// The LAMMPS bridge (docs/lammps.md): the deck carries our contact law, masses, geometry
// and run plan as the numbers physics.md §3 gives (recomputed here from the material constants,
// not from the code under test); the dump reader refuses bad files naming the file and
// line; the replay counts outlet crossings and recycled grains of hand-made dumps exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/input_error.hpp"
#include "interop/lammps_dump.hpp"
#include "interop/lammps_export.hpp"
#include "interop/replay.hpp"
#include "tests/test_util.hpp"

using namespace hopper;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path p = fs::temp_directory_path() / ("hopper_lammps_" + std::string(info->name()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The words of the first line starting with `key` (a LAMMPS command).
std::vector<std::string> line_of(const std::string& deck, const std::string& key) {
  std::istringstream in(deck);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(key + " ", 0) == 0) {
      std::istringstream w(l);
      std::vector<std::string> out;
      for (std::string t; w >> t;) out.push_back(t);
      return out;
    }
  ADD_FAILURE() << "no line starting with " << key;
  return {};
}

std::string fmt_g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

double word(const std::vector<std::string>& w, std::size_t k) { return k < w.size() ? std::stod(w[k]) : NAN; }

struct Grain {  // one dump line
  std::int64_t id;
  double x, y, vx, vy, r;
};

void write_dump(const fs::path& p, std::int64_t step, const std::vector<Grain>& g, const std::string& cols =
                                                                                     "id type x y vx vy radius omegaz fx fy") {
  std::ofstream o(p);
  o << "ITEM: TIMESTEP\n" << step << "\nITEM: NUMBER OF ATOMS\n" << g.size() << "\n";
  o << "ITEM: BOX BOUNDS ff pp pp\n0 0.024\n0 0.06\n-0.02 0.02\nITEM: ATOMS " << cols << "\n";
  o.precision(17);
  for (const auto& a : g) o << a.id << " 1 " << a.x << " " << a.y << " " << a.vx << " " << a.vy << " " << a.r << " 0 0 0\n";
}

}  // namespace

TEST(LammpsExport, TsujiMappingGivesOurDampingCoefficient) {
  // Ours: eta_n = 2 sqrt(5/6) |beta| sqrt(S_n m*), S_n = 2 E* a; LAMMPS tsuji with kn = (4/3) E*:
  // eta_n = alpha sqrt(m* kn a), so alpha = sqrt(5) |beta|. For e = 0.5: 0.48177 -> e_tsuji 0.36665.
  const double e = 0.5, beta = std::log(e) / std::sqrt(std::log(e) * std::log(e) + M_PI * M_PI);
  const double alpha = std::sqrt(5.0) * std::abs(beta);
  EXPECT_NEAR(alpha, 0.48177, 1e-5);
  const double et = tsuji_restitution_for_alpha(alpha);
  EXPECT_NEAR(et, 0.36665, 1e-5);
  EXPECT_NEAR(tsuji_alpha(et), alpha, 1e-12);
  EXPECT_THROW(tsuji_restitution_for_alpha(2.0), InputError);  // beyond alpha(0) = 1.2728
}

TEST(LammpsExport, DeckCarriesTheSceneNumbers) {
  Scene s = test::small_hopper();
  s.source = "tiny";
  const std::vector<GrainSpec> pile = {{0.005, 0.0095, 0.01, -0.02, 3.0, 0.001, 0},
                                       {0.012, 0.0094, 0, 0, 0, 0.0012, 1}};
  const auto dir = fresh_dir("deck");
  const LammpsRunPlan plan = write_lammps_hopper_run(s, pile, dir.string(), "pile.bin");
  ASSERT_TRUE(fs::is_directory(dir / "dump"));  // LAMMPS does not make the dump folder
  const std::string deck = slurp(dir / "in.hopper");

  // Material: E = 1 GPa, nu = 0.3 for grains and walls (the defaults).
  const double E = s.material.youngs_modulus_pa, nu = s.material.poisson_ratio;
  const double e_star = 1.0 / (2 * (1 - nu * nu) / E), g_star = 1.0 / (2 * 2 * (2 - nu) * (1 + nu) / E);
  const auto pc = line_of(deck, "pair_coeff");  // pair_coeff * * hertz kn e tangential mindlin kt xgt mu damping tsuji
  ASSERT_GE(pc.size(), 13u);
  EXPECT_EQ(pc[3], "hertz");
  EXPECT_NEAR(word(pc, 4), 4.0 / 3.0 * e_star, 1e-6 * e_star);
  EXPECT_NEAR(word(pc, 5), 0.36665, 1e-5);  // e = 0.5 mapped
  EXPECT_EQ(pc[7], "mindlin");
  EXPECT_NEAR(word(pc, 8), 8 * g_star, 1e-6 * g_star);
  EXPECT_NEAR(word(pc, 9), std::sqrt(8 * g_star / (2 * e_star)), 1e-9);
  EXPECT_DOUBLE_EQ(word(pc, 10), s.material.friction);
  EXPECT_EQ(pc[11], "damping");
  EXPECT_EQ(pc[12], "tsuji");
  EXPECT_EQ(pc.size(), 13u) << "no limit_damping: attractive F_n is not clamped by default";

  // Disks of thickness T: m = rho pi r^2 T per type.
  const double T = s.hopper.thickness_m, rho = s.grains.density_kg_m3;
  EXPECT_NEAR(word(line_of(deck, "set type 1"), 4), rho * M_PI * 1e-6 * T, 1e-15);
  EXPECT_NEAR(word(line_of(deck, "set type 2"), 4), rho * M_PI * 1.44e-6 * T, 1e-15);
  // 2D, periodic y (recycling), gravity g sin 18 deg along -y, the scene's dt.
  EXPECT_EQ(line_of(deck, "dimension")[1], "2");
  EXPECT_EQ(line_of(deck, "boundary"), (std::vector<std::string>{"boundary", "f", "p", "p"}));
  const auto grav = line_of(deck, "fix grav");
  EXPECT_NEAR(word(grav, 4), 9.81 * std::sin(18 * M_PI / 180), 1e-12);
  EXPECT_EQ(grav[6] + grav[7] + grav[8], "0-10");
  EXPECT_DOUBLE_EQ(word(line_of(deck, "timestep"), 1), s.time.dt_s);
  EXPECT_NE(deck.find("fix integ all nve/sphere disc"), std::string::npos);
  // Walls: x = 0 and W; baffles with top at Hb and the outlet gap D centred.
  const auto ws = line_of(deck, "fix wside");
  EXPECT_EQ(ws[ws.size() - 3], "xplane");
  EXPECT_DOUBLE_EQ(word(ws, ws.size() - 1), s.hopper.width_m);
  const auto lb = line_of(deck, "region lbaf"), rb = line_of(deck, "region rbaf");
  const double W = s.hopper.width_m, D = s.hopper.outlet_m, Hb = s.hopper.baffle_height_m;
  EXPECT_NEAR(word(lb, 4), (W - D) / 2, 1e-15);
  EXPECT_NEAR(word(rb, 3), (W + D) / 2, 1e-15);
  EXPECT_DOUBLE_EQ(word(lb, 6), Hb);
  EXPECT_NEAR(Hb - word(lb, 5), 1e-3 * s.grains.small_diameter_m, 1e-12);
  // The run: one dump per sample, transient + duration.
  EXPECT_EQ(plan.dump_every, 10000);  // 0.01 s / 1 us
  EXPECT_EQ(plan.steps, 40 * 10000);  // (0.1 + 0.3) s / 0.01 s samples
  EXPECT_EQ(line_of(deck, "run")[1], "400000");
  const auto dump = line_of(deck, "dump");
  EXPECT_EQ(dump[4], "10000");
  EXPECT_EQ(dump[5], "dump/dump.*.txt");

  // The data file: ids from 1, type by species, diameter, position; velocities with omega.
  const std::string data = slurp(dir / "data.hopper");
  EXPECT_NE(data.find("2 atoms"), std::string::npos);
  const auto box_y = line_of(data, "0");  // "0 H ylo yhi" follows "0 W xlo xhi"
  EXPECT_DOUBLE_EQ(word(box_y, 1), s.hopper.width_m);
  EXPECT_NE(data.find(" ylo yhi"), std::string::npos);
  EXPECT_DOUBLE_EQ(word(line_of(data, "0 " + fmt_g(s.hopper.height_m)), 1), s.hopper.height_m);  // y periodic over [0, H]
  const auto atom2 = line_of(data, "2 2");  // id type diameter density x y z
  ASSERT_EQ(atom2.size(), 7u);
  EXPECT_DOUBLE_EQ(word(atom2, 2), 0.0024);
  EXPECT_DOUBLE_EQ(word(atom2, 3), 7800);
  EXPECT_DOUBLE_EQ(word(atom2, 4), 0.012);
  EXPECT_DOUBLE_EQ(word(atom2, 5), 0.0094);
  const auto vel1 = line_of(data, "1 0.01");  // id vx vy vz wx wy wz
  ASSERT_EQ(vel1.size(), 7u);
  EXPECT_DOUBLE_EQ(word(vel1, 2), -0.02);
  EXPECT_DOUBLE_EQ(word(vel1, 6), 3.0);
}

TEST(LammpsExport, RefusesWhatItCannotTranslate) {
  Scene s = test::small_hopper();
  s.grains.polydispersity = 0.1;
  EXPECT_THROW(require_lammps_translatable(s, "x"), InputError);
  const auto dir = fresh_dir("outside");
  Scene t = test::small_hopper();
  const std::vector<GrainSpec> bad = {{0.005, -0.001, 0, 0, 0, 0.001, 0}};
  EXPECT_THROW(write_lammps_hopper_run(t, bad, dir.string(), ""), InputError);
}

TEST(LammpsDump, ReadsColumnsInAnyOrderAndTheTime) {
  const auto dir = fresh_dir("read");
  {
    std::ofstream o(dir / "d.txt");
    o << "ITEM: TIMESTEP\n500\nITEM: TIME\n0.0005\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff pp pp\n0 1\n0 1\n0 1\n"
      << "ITEM: ATOMS radius vy vx y x type id\n0.001 -0.5 0.25 0.02 0.01 1 7\n0.0012 0 0 0.03 0.015 2 3\n";
  }
  const auto f = read_lammps_dump((dir / "d.txt").string());
  EXPECT_EQ(f.step, 500);
  ASSERT_TRUE(f.time_s.has_value());
  EXPECT_DOUBLE_EQ(*f.time_s, 0.0005);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.id[0], 7);
  EXPECT_EQ(f.type[1], 2);
  EXPECT_DOUBLE_EQ(f.vy[0], -0.5);
  EXPECT_DOUBLE_EQ(f.x[1], 0.015);
  EXPECT_TRUE(f.omegaz.empty());
  EXPECT_TRUE(f.fx.empty());
}

TEST(LammpsDump, BadFilesNameTheFileAndLine) {
  const auto dir = fresh_dir("bad");
  const std::vector<Grain> two = {{1, 0.01, 0.02, 0, 0, 0.001}, {2, 0.012, 0.02, 0, 0, 0.001}};
  auto expect_error = [&](const std::string& name, const std::string& text, const std::string& what) {
    { std::ofstream(dir / name) << text; }
    try {
      read_lammps_dump((dir / name).string());
      ADD_FAILURE() << name << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / name).string() + ":"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  write_dump(dir / "good.txt", 0, two);
  const std::string good = slurp(dir / "good.txt");
  // Truncated: the last atom line missing.
  expect_error("trunc.txt", good.substr(0, good.rfind("2 1 "))," truncated: 1 of 2 atom lines");
  // A NaN position (LAMMPS prints "nan" when a run blew up), on line 11.
  std::string nan = good;
  nan.replace(nan.rfind("0.012"), 5, "nan");
  expect_error("nan.txt", nan, ":11: x = \"nan\" is not a finite number");
  // A missing column.
  write_dump(dir / "nocol.txt", 0, two, "id type x y vx radius omegaz fx fy");
  expect_error("nocol2.txt", slurp(dir / "nocol.txt"), ":9: column \"vy\" missing");
  expect_error("nohead.txt", "ITEM: NUMBER OF ATOMS\n2\n", ":1: expected \"ITEM: TIMESTEP\"");
  EXPECT_THROW(list_lammps_dumps((dir / "none").string()), InputError);
}

TEST(LammpsReplay, CountsOutletCrossingsAndRecycledGrains) {
  Scene s = test::small_hopper();  // Hb 8 mm, H 60 mm, dt 1 us
  s.run.transient_s = 0.02, s.run.duration_s = 0.04, s.run.sample_interval_s = 0.01, s.run.block_count = 2;
  const double r = s.small_radius(), rb = 0.5 * s.big_diameter(), Hb = s.hopper.baffle_height_m;
  const double H = s.hopper.height_m;
  const auto dir = fresh_dir("replay");
  // Grain 1 crosses Hb downwards in the 1st measured sample; grain 2 is above Hb, then
  // (4th measured sample) below y = 0 and back at the top: out through the outlet,
  // counted once, recycled once; grain 3 (big) stays put; grain 4 crosses during the
  // transient (not measured).
  auto frame = [&](int k) {
    std::vector<Grain> g;
    g.push_back({1, 0.012, k < 3 ? Hb + 0.002 : Hb - 0.003, 0, -0.1, r});
    g.push_back({2, 0.012, k < 6 ? Hb + 0.001 : H - 0.002, 0, -0.5, r});
    g.push_back({3, 0.004, 0.02, 0, 0, rb});
    g.push_back({4, 0.010, k < 1 ? Hb + 0.001 : Hb - 0.002, 0, -0.1, r});
    return g;
  };
  for (int k = 0; k <= 6; ++k) write_dump(dir / ("dump." + std::to_string(k * 10000) + ".txt"), k * 10000, frame(k));
  ReplayInfo info;
  info.version = "test";
  const Results res = replay_dumps(s, dir.string(), info);
  EXPECT_EQ(res.engine, "lammps");
  EXPECT_EQ(res.grains, 4u);
  EXPECT_EQ(res.fill.n_small, 3);
  EXPECT_EQ(res.fill.n_big, 1);
  EXPECT_EQ(res.timing.recycled, 1u);
  ASSERT_EQ(res.t_s.size(), 4u);
  EXPECT_NEAR(res.t_s.front(), 0.03, 1e-12);
  const double mS = s.small_mass();
  const auto& flow = res.measurements.at("outlet_flow");
  EXPECT_NEAR(flow.values.at("mass_out_kg"), 2 * mS, 1e-15);
  const auto& q = flow.series.at("flow_rate").values;
  ASSERT_EQ(q.size(), 4u);
  EXPECT_NEAR(q[0], 1 / 0.01, 1e-9);  // one small grain in 0.01 s = 100 m_S/s
  EXPECT_NEAR(q[1], 0, 1e-9);
  EXPECT_NEAR(q[3], 100, 1e-9);
  EXPECT_NEAR(res.outlet_flow().mean, 50, 1e-9);
  // KE from the snapshot: the replayed kinetic-energy series of the last sample.
  const auto& ke = res.measurements.at("kinetic_energy").series.at("kinetic_energy").values;
  EXPECT_NEAR(ke.back(), 0.5 * mS * (0.01 + 0.25 + 0.01), 1e-15);
}

TEST(LammpsReplay, RefusesInconsistentDumps) {
  Scene s = test::small_hopper();
  const double r = s.small_radius();
  const auto dir = fresh_dir("ids");
  write_dump(dir / "dump.0.txt", 0, {{1, 0.01, 0.02, 0, 0, r}, {2, 0.012, 0.02, 0, 0, r}});
  write_dump(dir / "dump.10000.txt", 10000, {{1, 0.01, 0.02, 0, 0, r}});
  EXPECT_THROW(replay_dumps(s, dir.string(), {}), InputError);  // a grain lost
  fs::remove(dir / "dump.10000.txt");
  write_dump(dir / "dump.5000.txt", 5000, {{1, 0.01, 0.02, 0, 0, r}, {2, 0.012, 0.02, 0, 0, r}});
  try {
    replay_dumps(s, dir.string(), {});
    ADD_FAILURE() << "a dump off the sample grid was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dump.5000.txt"), std::string::npos) << e.what();
  }
  fs::remove(dir / "dump.5000.txt");
  write_dump(dir / "dump.10000.txt", 10000, {{1, 0.01, 0.02, 0, 0, r}, {2, 0.012, 0.02, 0, 0, 1.7 * r}});
  EXPECT_THROW(replay_dumps(s, dir.string(), {}), InputError);  // a radius of neither species
}

// The replay is our run loop over the dumps (run/run.hpp run_phases): the planned samples
// are measured and dumps after them ignored with a note; a missing dump is refused by name
// (a sample cannot span two intervals in the loop).
TEST(LammpsReplay, RunsThePlannedSamplesOfTheLoop) {
  Scene s = test::small_hopper();
  s.run.transient_s = 0.01, s.run.duration_s = 0.02, s.run.sample_interval_s = 0.01, s.run.block_count = 2;
  const double r = s.small_radius(), Hb = s.hopper.baffle_height_m;
  const auto dir = fresh_dir("plan");
  // One grain crosses Hb in each sample after the first.
  auto frame = [&](int k) {
    std::vector<Grain> g;
    for (int i = 0; i < 5; ++i) g.push_back({i + 1, 0.004 + 0.004 * i, i < k ? Hb - 0.003 : Hb + 0.003, 0, -0.1, r});
    return g;
  };
  for (int k = 0; k <= 5; ++k) write_dump(dir / ("dump." + std::to_string(k * 10000) + ".txt"), k * 10000, frame(k));
  testing::internal::CaptureStderr();
  const Results res = replay_dumps(s, dir.string(), {});
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("dump.40000.txt: after the planned 3 samples, ignored"), std::string::npos) << err;
  ASSERT_EQ(res.t_s.size(), 2u);  // 1 transient + 2 measured samples, dumps 1..3
  EXPECT_NEAR(res.t_s.back(), 0.03, 1e-12);
  EXPECT_NEAR(res.measurements.at("outlet_flow").values.at("mass_out_kg"), 2 * s.small_mass(), 1e-15);
  EXPECT_EQ(res.timing.steps, 30000u);
  EXPECT_EQ(res.scene.fill_hash, fill_hash(s, "dem"));
  fs::remove(dir / "dump.20000.txt");
  try {
    replay_dumps(s, dir.string(), {});
    ADD_FAILURE() << "a missing dump was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dump.30000.txt: step 30000: the dump of step 20000 is missing"),
              std::string::npos)
        << e.what();
  }
}
