#include "interop/structure_export.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <ostream>

#include "core/rng.hpp"
#include "core/scene_diff.hpp"
#include "core/scene_reader.hpp"
#include "io/atomic_file.hpp"
#include "io/results_json.hpp"
#include "measure/pile_structure.hpp"
#include "run/engines.hpp"
#include "run/state_files.hpp"

namespace hopper {

void write_structure_csv(const std::string& path, const Snapshot& s, const GrainStructure& g, const Rect& region,
                         const CsvMeta& about) {
  const auto in = [&](double x, double y) { return x >= region.x0 && x < region.x1 && y >= region.y0 && y < region.y1; };
  const StructureSummary m = summarize_structure(s, g, in);
  write_atomic(path, [&](std::ostream& o) {
    o << "# hopper pile structure (measure/structure.hpp, physics.md §6.10)\n";
    for (const auto& [k, v] : about) o << "# " << k << " = " << v << '\n';
    o << fmt::format("# neighbour_factor = {:g}, crystalline_threshold = {:g}, crystalline_min_neighbours = {}\n",
                     kNeighbourFactor, kCrystallineThreshold, kCrystallineMinNeighbours);
    o << fmt::format("# bulk_region_m = {:.9g},{:.9g},{:.9g},{:.9g}\n", region.x0, region.y0, region.x1, region.y1);
    o << fmt::format("# pile_grains = {}\n", m.grains);
    o << fmt::format("# pile_psi6_global = {:.17g}\n", m.psi6_global);
    o << fmt::format("# pile_psi6_local = {:.17g}\n", m.psi6_local);
    o << fmt::format("# pile_crystalline_fraction = {:.17g}\n", m.crystalline_fraction);
    o << fmt::format("# pile_z = {:.17g}\n", m.z);
    o << "id,x_m,y_m,radius_m,species,psi6_abs,psi6_arg_rad,neighbours,contacts,rattler,crystalline,in_bulk\n";
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!s.active[i]) continue;
      const double a = std::abs(g.psi6[i]);
      const bool crystal = a >= kCrystallineThreshold && g.neighbours[i] >= kCrystallineMinNeighbours;
      o << fmt::format("{},{:.9g},{:.9g},{:.9g},{},{:.9g},{:.9g},{},{},{},{},{}\n", s.id[i], s.x[i], s.y[i],
                       s.radius[i], int(s.species[i]), a, g.neighbours[i] ? std::arg(g.psi6[i]) : 0.0,
                       g.neighbours[i], g.contacts[i], int(g.rattler[i]), int(crystal), int(in(s.x[i], s.y[i])));
    }
  });
}

std::string fill_protocol_changes(const Scene& s) {
  std::string out;
  for (const auto& d : scene_differences(parse_scene("", "defaults"), s))
    if (d.key.rfind("fill.", 0) == 0) out += fmt::format("{}{}={}", out.empty() ? "" : ", ", d.key, d.b);
  return out;
}

PileSource pile_source(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path d(dir);
  PileSource p;
  for (const char* name : {"fill.json", "results.json"})
    if (fs::is_regular_file(d / name)) {
      p.results = (d / name).string();
      break;
    }
  if (p.results.empty())
    throw SceneError(fmt::format("{}: neither fill.json nor results.json (not a folder of `hopper fill` or "
                                 "`hopper run`)",
                                 dir));
  const Results r = read_results(p.results);
  if (!r.hopper) throw SceneError(fmt::format("{}: a free scene has no pile", p.results));
  p.scene = parse_scene(r.scene.resolved_toml, r.scene.source.empty() ? p.results : r.scene.source);
  p.engine = r.engine;
  if (fs::is_regular_file(d / "pile.bin")) p.pile = (d / "pile.bin").string();
  else if (!r.fill.pile_from.empty() && fs::is_regular_file(r.fill.pile_from)) p.pile = r.fill.pile_from;
  else
    throw SceneError(fmt::format("{}: no pile.bin{}", dir,
                                 r.fill.pile_from.empty()
                                     ? ""
                                     : fmt::format(", and the pile it started from ({}) is not there", r.fill.pile_from)));
  return p;
}

StructureSummary export_pile_structure(const Scene& s, const std::string& engine, const std::string& pile,
                                       const std::string& csv_path) {
  auto sim = make_engine(s, engine, 1);
  Rng rng(s.seed);
  load_pile(pile, s, *sim, rng, false);
  Snapshot snap;
  sim->snapshot(snap);
  const GrainStructure g = grain_structure(snap);
  const Rect region = structure_bulk_region(s, snap);
  write_structure_csv(csv_path, snap, g, region,
                      {{"scene", s.source}, {"engine", engine}, {"pile", pile}, {"fill_protocol", fill_protocol_changes(s)}});
  return summarize_structure(snap, g, region);
}

}  // namespace hopper
