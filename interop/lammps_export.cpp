#include "interop/lammps_export.hpp"

#include <fmt/format.h>
#include <fmt/os.h>

#include <cmath>
#include <filesystem>

#include "core/input_error.hpp"
#include "core/material.hpp"
#include "core/rng.hpp"
#include "run/engines.hpp"
#include "io/results_json.hpp"
#include "run/run.hpp"
#include "run/state_files.hpp"

namespace hopper {

double tsuji_alpha(double e) {
  const double c[] = {1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218};
  double a = 0, p = 1;
  for (double k : c) a += k * p, p *= e;
  return a;
}

double tsuji_restitution_for_alpha(double alpha) {
  double lo = 0, hi = 1;  // alpha(lo) >= alpha >= alpha(hi)
  if (alpha > tsuji_alpha(lo) || alpha < tsuji_alpha(hi))
    throw InputError(fmt::format("LAMMPS damping tsuji cannot represent alpha = {:g} (range {:g} .. {:g}): "
                                 "material.restitution is too small",
                                 alpha, tsuji_alpha(hi), tsuji_alpha(lo)));
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {
LammpsContact map(const PairMaterial& m) {
  // Ours: F_n = (2/3) S_n dn + damp sqrt(S_n m*) v_n, S_n = 2 E* a, a = sqrt(R* dn).
  // LAMMPS hertz + tsuji: F_n = kn a dn + alpha sqrt(m* kn a) v_n, kn = (4/3) E*.
  // Equal when alpha = damp sqrt(2 E* / kn) = damp sqrt(3/2).
  LammpsContact c{};
  c.kn = 4.0 / 3.0 * m.e_star;
  c.kt = m.st_modulus;
  c.alpha = m.damp * std::sqrt(1.5);
  c.e_tsuji = tsuji_restitution_for_alpha(c.alpha);
  // Ours: eta_t = damp sqrt(S_t m*), S_t = st_modulus a; LAMMPS: eta_t = xgt eta_n.
  c.xgt = std::sqrt(m.st_modulus / (2.0 * m.e_star));
  c.mu = m.mu;
  return c;
}
}  // namespace

LammpsContact lammps_grain_grain(const Scene& s) { return map(grain_grain_material(s)); }
LammpsContact lammps_grain_wall(const Scene& s) { return map(grain_wall_material(s)); }

std::string lammps_granular_model(const LammpsContact& c, bool limit_damping) {
  // `hertz` (not hertz/material) takes kn directly, so no mixing rule of LAMMPS's enters;
  // the same for kt: both are the effective pair values computed by core/material.cpp.
  return fmt::format("hertz {:.17g} {:.17g} tangential mindlin {:.17g} {:.17g} {:.17g} damping tsuji{}", c.kn,
                     c.e_tsuji, c.kt, c.xgt, c.mu, limit_damping ? " limit_damping" : "");
}

void require_lammps_translatable(const Scene& s, const std::string& who) {
  if (s.kind != SceneKind::hopper) throw InputError(who + ": needs a hopper scene (scene.kind = \"hopper\")");
  if (!s.walls.empty()) throw InputError(who + ": explicit [[wall]] segments are not translated to LAMMPS");
  if (s.grains.polydispersity > 0)
    throw InputError(who + ": masses are set per LAMMPS type; grains.polydispersity must be 0");
  if (s.plate.on())
    throw InputError(who + ": friction against the plate (plate.friction, plate.spin_friction; physics.md §3.1) is "
                           "not translated to LAMMPS; both must be 0");
}

void write_lammps_data(const std::string& path, const Scene& s, std::span<const GrainSpec> grains,
                       const LammpsBox& b, const std::string& title) {
  auto out = fmt::output_file(path);
  out.print("LAMMPS data file: {}, scene {}, {} grains\n\n", title, s.source, grains.size());
  out.print("{} atoms\n2 atom types\n\n", grains.size());
  out.print("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n", b.xlo, b.xhi, b.ylo,
            b.yhi, b.zlo, b.zhi);
  // atom-ID type diameter density x y z; the mass is set per type in the deck.
  out.print("Atoms # sphere\n\n");
  for (std::size_t k = 0; k < grains.size(); ++k) {
    const auto& g = grains[k];
    out.print("{} {} {:.17g} {:.17g} {:.17g} {:.17g} 0\n", k + 1, g.species ? 2 : 1, 2 * g.radius,
              s.grains.density_kg_m3, g.x, g.y);
  }
  out.print("\nVelocities\n\n");  // atom-ID vx vy vz omegax omegay omegaz
  for (std::size_t k = 0; k < grains.size(); ++k) {
    const auto& g = grains[k];
    out.print("{} {:.17g} {:.17g} 0 0 0 {:.17g}\n", k + 1, g.vx, g.vy, g.omega);
  }
}

std::string lammps_model_lines(const Scene& s, const std::string& data_file, const std::string& boundary) {
  const double m_small = disk_mass(s, s.small_radius()), m_big = disk_mass(s, 0.5 * s.big_diameter());
  const LammpsContact gg = lammps_grain_grain(s), gw = lammps_grain_wall(s);
  const bool lim = s.contact.clamp_attractive;
  const double skin = s.neighbor.skin_fraction * s.grains.small_diameter_m;
  std::string o;
  o += fmt::format("units si\ndimension 2\natom_style sphere\natom_modify map array\nboundary {}\n"
                   "comm_modify vel yes\n",
                   boundary);
  o += fmt::format("read_data {}\n", data_file);
  o += fmt::format("# disks: m = rho pi r^2 T (T = {:g} m); fix nve/sphere disc gives I = m r^2 / 2\n",
                   s.hopper.thickness_m);
  o += fmt::format("set type 1 mass {:.17g}\nset type 2 mass {:.17g}\n", m_small, m_big);
  o += "variable mtot equal mass(all)\nprint \"LAMMPS_TOTAL_MASS_KG ${mtot}\"\n\n";
  o += fmt::format("neighbor {:.17g} bin\nneigh_modify delay 0 every 1 check yes\n\n", skin);
  o += fmt::format("# grain-grain: kn = (4/3)E*, kt = 8G*, tsuji e chosen so alpha = {:.6g} (ours, e = {:g})\n",
                   gg.alpha, s.material.restitution);
  o += fmt::format("pair_style granular\npair_coeff * * {}\n\n", lammps_granular_model(gg, lim));
  o += "# side walls x = 0 and x = W\n";
  o += fmt::format("fix wside all wall/gran granular {} xplane 0.0 {:.17g}\n", lammps_granular_model(gw, lim),
                   s.hopper.width_m);
  return o;
}

std::string lammps_baffle_lines(const Scene& s, bool outlet_open, double zhalf) {
  const double W = s.hopper.width_m, Hb = s.hopper.baffle_height_m;
  const double a = 0.5 * (W - s.hopper.outlet_m), b = 0.5 * (W + s.hopper.outlet_m);
  const double thin = kThinBaffle_dS * s.grains.small_diameter_m;  // our baffles have no thickness
  const std::string wm = lammps_granular_model(lammps_grain_wall(s), s.contact.clamp_attractive);
  std::string o = fmt::format(
      "# outlet baffles (ours: zero-thickness segments; here blocks {:g} m thick whose top is y = Hb)\n", thin);
  if (outlet_open && s.hopper.outlet_m > 0) {
    o += fmt::format("region lbaf block 0 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} side out units box\n", a,
                     Hb - thin, Hb, -zhalf, zhalf);
    o += fmt::format("region rbaf block {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} side out units box\n", b, W,
                     Hb - thin, Hb, -zhalf, zhalf);
    o += fmt::format("fix wlbaf all wall/gran/region granular {} region lbaf\n", wm);
    o += fmt::format("fix wrbaf all wall/gran/region granular {} region rbaf\n", wm);
  } else {
    o += fmt::format("region floor block 0 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} side out units box\n", W,
                     Hb - thin, Hb, -zhalf, zhalf);
    o += fmt::format("fix wfloor all wall/gran/region granular {} region floor\n", wm);
  }
  return o;
}

std::string lammps_integration_lines(const Scene& s) {
  return fmt::format("fix integ all nve/sphere disc\nfix grav all gravity {:.17g} vector 0 -1 0\n"
                     "fix twod all enforce2d\ntimestep {:.17g}\n",
                     s.gravity.effective(), s.time.dt_s);
}

LammpsRunPlan lammps_run_plan(const Scene& s) {
  LammpsRunPlan p;
  const double dt = s.time.dt_s;
  // As the run loop: whole samples of llround(sample / dt) steps, transient then measure.
  p.dump_every = std::max<std::int64_t>(1, std::llround(s.run.sample_interval_s / dt));
  const std::int64_t samples =
      std::llround(s.run.transient_s / s.run.sample_interval_s) + std::llround(s.run.duration_s / s.run.sample_interval_s);
  p.steps = samples * p.dump_every;
  return p;
}

LammpsRunPlan write_lammps_hopper_run(const Scene& s, std::span<const GrainSpec> pile, const std::string& dir,
                                      const std::string& pile_from) {
  require_lammps_translatable(s, "export lammps");
  const double W = s.hopper.width_m, H = s.hopper.height_m;
  for (const auto& g : pile)
    if (!(g.y >= 0 && g.y < H && g.x > 0 && g.x < W))
      throw InputError(fmt::format("export lammps: a grain of the pile lies outside the hopper (x = {:g} m, y = {:g} "
                                   "m; hopper {:g} x {:g} m)",
                                   g.x, g.y, W, H));
  std::filesystem::create_directories(dir + "/dump");
  const double zhalf = 10 * s.max_diameter();
  // y periodic over [0, H]: a grain leaving through y = 0 reappears at y + H with x and
  // velocity kept, as our recycling, but with no check for overlap on re-entry.
  write_lammps_data(dir + "/data.hopper", s, pile, {0, W, 0, H, -zhalf, zhalf},
                    "settled pile from " + (pile_from.empty() ? std::string("hopper fill") : pile_from));
  const LammpsRunPlan plan = lammps_run_plan(s);
  auto out = fmt::output_file(dir + "/in.hopper");
  out.print("# Generated by `hopper export lammps` (interop/lammps_export.cpp) from scene {}.\n", s.source);
  out.print("# The opened hopper run of our protocol: same pile, masses, contact law, walls, dt and skin;\n");
  out.print("# recycling by a periodic y boundary (docs/lammps.md). Run in this folder:\n");
  out.print("#   lmp -in in.hopper        then   hopper import lammps dump --scene SCENE --out RUN_DIR\n");
  out.print("# pile: {}\n\n", pile_from.empty() ? "hopper fill" : pile_from);
  out.print("{}", lammps_model_lines(s, "data.hopper", "f p p"));
  out.print("{}\n", lammps_baffle_lines(s, true, zhalf));
  out.print("{}\n", lammps_integration_lines(s));
  out.print("# one dump per sample (run.sample_interval_s = {:g} s); fx fy include gravity\n",
            s.run.sample_interval_s);
  out.print("dump snap all custom {} dump/dump.*.txt id type x y vx vy radius omegaz fx fy\n", plan.dump_every);
  out.print("dump_modify snap sort id format float %.17g\n");
  out.print("compute ket all ke\nthermo_style custom step atoms c_ket\n");
  out.print("thermo_modify lost error norm no\nthermo {}\n", 10 * plan.dump_every);
  out.print("# run.transient_s = {:g} s + run.duration_s = {:g} s\n", s.run.transient_s, s.run.duration_s);
  out.print("run {}\n", plan.steps);
  return plan;
}

}  // namespace hopper

namespace hopper {

std::vector<GrainSpec> settled_pile_grains(const Scene& s, const std::string& engine, const std::string& pile_path,
                                           const std::string& dir, bool progress) {
  auto sim = make_engine(s, engine, 1);
  if (!pile_path.empty()) {
    Rng rng(s.seed);
    load_pile(pile_path, s, *sim, rng, false);
  } else {
    RunOptions opt;
    opt.out_dir = dir, opt.fill_only = true, opt.progress = progress, opt.write_snapshots = false;
    const Results r = run_scene(s, *sim, opt).results;
    write_results(dir + "/fill.json", r);
  }
  Snapshot snap;
  sim->snapshot(snap);
  std::vector<GrainSpec> g;
  for (std::size_t k = 0; k < snap.size(); ++k)
    if (snap.active[k])
      g.push_back({snap.x[k], snap.y[k], snap.vx[k], snap.vy[k], snap.omega[k], snap.radius[k], snap.species[k]});
  return g;
}

}  // namespace hopper
