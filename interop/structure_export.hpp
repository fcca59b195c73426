// `hopper export structure`: the settled pile's per-grain structure (physics.md §6.10, the
// rules of measure/structure.hpp, one implementation) as a CSV that `hopper plot` draws
// (pile_psi6.png) and any other tool can read. Lengths in metres.
//
//   # hopper pile structure (measure/structure.hpp, physics.md §6.10)
//   # scene = <source>            (and engine, pile: where it came from)
//   # fill_protocol = fill.friction=0, ...   (the [fill] keys that differ from the defaults)
//   # neighbour_factor = 1.2, ...  (the rules)
//   # bulk_region_m = x0,y0,x1,y1
//   # pile_grains = N            (the grains whose centres lie in the bulk region)
//   # pile_psi6_global = ...     (|mean psi_6,i| over them)
//   # pile_psi6_local = ...      (mean |psi_6,i|)
//   # pile_crystalline_fraction = ...
//   # pile_z = ...
//   id,x_m,y_m,radius_m,species,psi6_abs,psi6_arg_rad,neighbours,contacts,rattler,crystalline,in_bulk
//
// One row per active grain in snapshot order. The pile_* lines are the observer `structure`'s
// pile values (measure/pile_structure.hpp) of the same pile: the same region, the same rule.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/scene.hpp"
#include "core/snapshot.hpp"
#include "measure/structure.hpp"

namespace hopper {

inline constexpr const char* kPileStructureCsv = "pile_structure.csv";

// The rows and the header of a pile's structure, for any snapshot (tests: hand-made lattices).
// `region`: the bulk region of the summary lines (in_bulk column); `about`: "# key = value"
// lines written first.
using CsvMeta = std::vector<std::pair<std::string, std::string>>;
void write_structure_csv(const std::string& path, const Snapshot& s, const GrainStructure& g, const Rect& region,
                         const CsvMeta& about = {});

// "fill.friction=0, fill.fill_height_mm=45": the [fill] keys of `s` that differ from the
// defaults (core/scene_params.cpp), "" when none.
std::string fill_protocol_changes(const Scene& s);

// What a folder of `hopper fill` (fill.json + pile.bin) or `hopper run` (results.json, and
// pile.bin when it filled, else the pile it started from) holds to export: the resolved
// scene, its engine and the pile file. Throws SceneError naming what is missing.
struct PileSource {
  Scene scene;
  std::string engine, pile, results;
};
PileSource pile_source(const std::string& dir);

// Loads `pile` into an engine of that name, measures it and writes the CSV; returns the
// summary over the bulk region (as the observer's pile_* values).
StructureSummary export_pile_structure(const Scene& s, const std::string& engine, const std::string& pile,
                                       const std::string& csv_path);

}  // namespace hopper
