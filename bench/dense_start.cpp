// hopper_bench_run: benchmark-only. Builds the dense pile of dense_pile.hpp for a scene,
// opens the outlet and advances a fixed number of steps, then prints one JSON object
// with the timing. With --write-lammps it also writes the same pile and contact law as
// a LAMMPS input (bench/lammps_compare.sh runs both).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "dense_pile.hpp"
#include "core/cpu_budget.hpp"
#include "core/material.hpp"
#include "core/scene_reader.hpp"
#include "engine/pair_kernel.hpp"
#include "lammps_input.hpp"
#include "version.hpp"

using namespace hopper;

namespace {
double cpu_seconds() {  // this process's user + system time, all threads
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::size_t count_contacts(const DemEngine& e) {  // grain-grain pairs that carried a force in the last pass
  std::size_t n = 0;
  const auto& p = e.pairs();
  for (std::size_t k = 0; k < p.size(); ++k) n += p.fx[k] != 0.0 || p.fy[k] != 0.0;
  return n;
}
}  // namespace

int main(int argc, char** argv) {
  exec_with_bounded_omp_spin(argv);  // as `hopper` (core/cpu_budget.hpp); a GOMP_SPINCOUNT or OMP_WAIT_POLICY of your own stands
  std::string scene_path = "data/scenes/paper.toml", lammps_dir;
  std::vector<std::string> sets;
  long steps = 20000;
  int threads = 1;
  double load_scale = 1.0;
  std::string layout = "deposit";
  bool closed = false, no_run = false, raw_threads = false;
  CLI::App app{"hopper_bench_run: time our DEM engine on a dense pile built without a pour (benchmark only)"};
  app.add_option("scene", scene_path, "scene file (TOML); default data/scenes/paper.toml");
  app.add_option("--set", sets, "override a parameter: section.key=value (repeatable)");
  app.add_option("--steps", steps, "steps to advance after the outlet opens")->check(CLI::Range(0L, 1000000000L));
  app.add_option("--threads", threads, "OpenMP threads")->check(CLI::Range(1, 256));
  app.add_option("--layout", layout, "deposit (default: sequential deposition with rolling) or lattice")
      ->check(CLI::IsMember({"deposit", "lattice"}));
  app.add_option("--load-scale", load_scale,
                 "lattice: scale of the estimated static load behind each initial overlap (0: touching)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_flag("--closed", closed, "keep the outlet closed (a static pile)");
  app.add_option("--write-lammps", lammps_dir, "also write dense.data and in.dense for LAMMPS into this folder");
  app.add_flag("--no-run", no_run, "build (and write) only; do not time");
  app.add_flag("--raw-threads", raw_threads,
               "use --threads as given: no lowering to the usable CPUs, no one-thread below "
               "DemEngine::kParallelMinGrains (to measure what those guard against)");
  CLI11_PARSE(app, argc, argv);
  const int asked = threads;
  if (std::string note; !raw_threads && (threads = usable_threads(threads, cpu_budget(), &note), !note.empty()))
    fmt::print(stderr, "{}\n", note);  // as `hopper run` does

  try {
    const Scene s = read_scene(scene_path, sets);
    if (const auto st = stability(s); !st.ok && !s.time.allow_unstable) throw SceneError(st.message);
    const auto t0 = std::chrono::steady_clock::now();
    const bench::DensePile pile = bench::build_dense_pile(
        s, layout == "lattice" ? bench::DenseLayout::lattice : bench::DenseLayout::deposit, load_scale);
    const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!lammps_dir.empty()) bench::write_lammps(s, pile, !closed, lammps_dir, steps);

    nlohmann::ordered_json j;
    j["engine"] = "dem";
    j["version"] = fmt::format("{} ({})", kVersion, kGitDescribe);
    j["scene"] = s.source;
    j["threads"] = threads;
    j["threads_asked"] = asked;
    j["raw_threads"] = raw_threads;
    j["grains"] = pile.grains.size();
    j["n_small"] = pile.n_small, j["n_big"] = pile.n_big, j["dropped"] = pile.dropped;
    j["mass_fraction_big"] = pile.mass_fraction_big;
    j["layout"] = layout;
    j["pile_top_mm"] = pile.top_m * 1e3;
    j["pile_packing"] = pile.packing;
    j["pile_build_s"] = build_s;
    j["outlet_open"] = !closed;
    j["steps"] = no_run ? 0 : steps;
    j["dt_s"] = s.time.dt_s;
    j["skin_m"] = s.neighbor.skin_fraction * s.grains.small_diameter_m;
    if (!lammps_dir.empty()) {
      const auto gg = bench::lammps_grain_grain(s);
      j["lammps"] = {{"dir", lammps_dir},
                     {"kn_pa", gg.kn},
                     {"kt_pa", gg.kt},
                     {"tsuji_alpha", gg.alpha},
                     {"tsuji_e", gg.e_tsuji},
                     {"xgammat", gg.xgt},
                     {"restitution", s.material.restitution},
                     {"small_diameter_m", s.grains.small_diameter_m},
                     {"small_mass_kg", disk_mass(s, s.small_radius())}};
    }
    if (!no_run) {
      auto e = bench::make_dense_engine(s, pile, threads, !closed);
      if (raw_threads) e->set_parallel_min_grains(0);
      j["simd"] = simd_target();  // the pair pass's target (HOPPER_SIMD forces one)
      e->compute_forces();  // zero velocities: only to count the initial contacts
      j["contacts_initial"] = count_contacts(*e);
      j["max_overlap_initial"] = e->max_overlap_fraction();
      const auto t1 = std::chrono::steady_clock::now();
      const double c1 = cpu_seconds();
      e->advance(double(steps) * s.time.dt_s);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      const double cpu = cpu_seconds() - c1;
      const auto& g = e->grains();
      double ket = 0, ker = 0, m = 0, my = 0;
      for (std::size_t k = 0; k < g.size(); ++k) {
        if (!g.active[k]) continue;
        const double mk = 1.0 / g.inv_mass[k];
        ket += 0.5 * mk * (g.vx[k] * g.vx[k] + g.vy[k] * g.vy[k]);
        ker += 0.5 * g.omega[k] * g.omega[k] / g.inv_inertia[k];
        m += mk, my += mk * g.y[k];
      }
      const auto& p = e->pairs();
      j["wall_s"] = wall;
      j["particle_steps_per_s"] = wall > 0 ? double(g.size()) * double(e->step()) / wall : 0.0;
      // CPU time of all threads: on a shared machine, the rate this run would have had
      // with its cores to itself (for 1 thread; for more it also counts barrier spinning).
      j["cpu_s"] = cpu;
      j["particle_steps_per_cpu_s"] = cpu > 0 ? double(g.size()) * double(e->step()) / cpu : 0.0;
      j["list_builds"] = e->stats().list_builds;
      j["pairs"] = p.size();
      j["contacts"] = count_contacts(*e);
      j["recycled"] = e->stats().recycled;
      j["total_mass_kg"] = m;
      j["ke_trans_j"] = ket, j["ke_rot_j"] = ker, j["y_cm_m"] = m > 0 ? my / m : 0.0;
    }
    std::puts(j.dump(2).c_str());
    return 0;
  } catch (const SceneError& ex) {
    std::fprintf(stderr, "%s\n", ex.what());
    return 2;
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "hopper_bench_run: %s\n", ex.what());
    return 1;
  }
}
