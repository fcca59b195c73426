// `hopper export lammps SCENE` / `hopper import lammps DUMP_DIR --scene SCENE` (docs/lammps.md);
// `hopper export structure FILL_OR_RUN_DIR` (interop/structure_export.hpp).
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "app/cli_errors.hpp"
#include "app/commands.hpp"
#include "app/input_checks.hpp"
#include "core/scene_reader.hpp"
#include "interop/lammps_export.hpp"
#include "interop/replay.hpp"
#include "interop/structure_export.hpp"
#include "io/results_json.hpp"
#include "run/engines.hpp"
#include "run/run.hpp"

namespace hopper {
namespace {

// `hopper export lammps`: the settled pile (--pile, or our fill) and the opened run as a
// LAMMPS deck (interop/lammps_export.hpp, docs/lammps.md).
int cmd_export_lammps(const SceneArgs& c) {
  const Scene s = load_scene(c);
  require_stable(s);
  require_lammps_translatable(s, "export lammps");
  if (!c.pile.empty()) require_readable("--pile", c.pile, "pile file");
  if (c.out.empty()) throw SceneError("export lammps: --out DIR is required");
  const OutputFolder folder(c.out);
  const auto pile = settled_pile_grains(s, c.engine, c.pile, c.out, !c.quiet);
  const auto plan = write_lammps_hopper_run(s, pile, c.out, c.pile);
  fmt::print("{}: {} grains; wrote {}/in.hopper and data.hopper ({} steps, a dump every {} into {}/dump/); run: "
             "(cd {} && lmp -in in.hopper)\n",
             s.source, pile.size(), c.out, plan.steps, plan.dump_every, c.out, c.out);
  return 0;
}

// `hopper export structure`: a pile's per-grain psi_6, neighbours and contacts as OUT/pile_structure.csv
// (interop/structure_export.hpp). The positional is a fill or run folder (its resolved scene,
// engine and pile.bin), or a scene file with --pile.
int cmd_export_structure(const SceneArgs& c) {
  if (c.out.empty()) throw SceneError("export structure: --out DIR is required");
  PileSource p;
  if (std::filesystem::is_directory(c.scene_path)) {
    if (!c.sets.empty() || c.seed)
      throw SceneError(fmt::format("export structure {}: a folder's scene is its own: no --set or --seed", c.scene_path));
    p = pile_source(c.scene_path);
    if (!c.pile.empty()) require_readable("--pile", c.pile, "pile file"), p.pile = c.pile;
  } else {
    p.scene = load_scene(c);
    if (c.pile.empty())
      throw SceneError("export structure: give a fill or run folder, or a scene file with --pile PILE");
    require_readable("--pile", c.pile, "pile file");
    p.pile = c.pile, p.engine = c.engine;
  }
  const OutputFolder folder(c.out);
  const std::string csv = c.out + "/" + kPileStructureCsv;
  const StructureSummary m = export_pile_structure(p.scene, p.engine, p.pile, csv);
  if (!c.quiet)
    fmt::print("{}: {} grains in the bulk region, psi6 global {:.4f}, local {:.4f}, crystalline {:.4f}; wrote {}\n",
               p.pile, m.grains, m.psi6_global, m.psi6_local, m.crystalline_fraction, csv);
  return 0;
}

// `hopper import lammps`: a LAMMPS dump sequence measured by our observers (interop/replay.hpp).
int cmd_import_lammps(const SceneArgs& c, const std::string& dump_dir) {
  const Scene s = load_scene(c);
  if (c.out.empty()) throw SceneError("import lammps: --out RUN_DIR is required");
  ReplayInfo info = lammps_replay_info(dump_dir);
  info.pile_from = dump_dir;
  if (!std::filesystem::is_directory(dump_dir))
    throw SceneError(fmt::format("import lammps: {}: not a folder of LAMMPS dumps", dump_dir));
  const OutputFolder folder(c.out);  // fields.bin is written beside results.json
  Results r = replay_dumps(s, dump_dir, info, c.out);  // reads and checks every dump before writing
  write_results(c.out + "/results.json", r);
  const Estimate& f = r.outlet_flow();
  fmt::print("{}: {} grains, {} ({}), outlet flow rate {:.2f} +- {:.2f} m_S/s ({}), {} recycled; results in "
             "{}/results.json\n",
             dump_dir, r.grains, r.version, r.engine, f.mean, f.stderr_, f.steady ? "steady" : "NOT steady",
             r.timing.recycled, c.out);
  return 0;
}

}  // namespace

void add_export(CLI::App& app, Commands& out) {
  auto c = std::make_shared<SceneArgs>();
  auto format = std::make_shared<std::string>();
  auto* exp = app.add_subcommand("export", "write a scene and its settled pile as another code's input (lammps), "
                                           "or a pile's per-grain psi_6 as CSV (structure)");
  exp->add_option("format", *format, "lammps, or structure (SCENE may then be a fill or run folder)")
      ->required()
      ->check(cli::one_of({"lammps", "structure"}));
  add_scene_options(exp, *c, false);
  exp->add_option("--out", c->out, "output folder: in.hopper, data.hopper, dump/ (structure: pile_structure.csv)")
      ->required();
  exp->add_option("--pile", c->pile, "the settled pile (pile.bin of `hopper fill`; default: fill first, lammps only)");
  exp->add_option("--engine", c->engine, "engine that reads the pile or fills: dem (default) or box2d")
      ->check(cli::one_of(engine_names()));
  exp->add_flag("--quiet", c->quiet, "no progress output");
  out.push_back({exp, [c, format] { return *format == "structure" ? cmd_export_structure(*c) : cmd_export_lammps(*c); }});
}

void add_import(CLI::App& app, Commands& out) {
  auto c = std::make_shared<SceneArgs>();
  auto format = std::make_shared<std::string>(), dump_dir = std::make_shared<std::string>();
  auto* imp = app.add_subcommand("import", "measure another code's run (a LAMMPS dump folder) as a hopper run");
  imp->add_option("format", *format, "lammps")->required()->check(cli::one_of({"lammps"}));
  imp->add_option("dumps", *dump_dir, "folder of dump.STEP.txt files written by the exported deck")->required();
  imp->add_option("--scene", c->scene_path, "the scene the deck was exported from")->required();
  imp->add_option("--set", c->sets, "override a parameter: section.key=value (as for the export)");
  imp->add_option("--out", c->out, "run folder for results.json")->required();
  out.push_back({imp, [c, format, dump_dir] { return cmd_import_lammps(*c, *dump_dir); }});
}

}  // namespace hopper
