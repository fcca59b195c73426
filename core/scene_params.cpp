#include "scene_params.hpp"

#include <array>
#include <cmath>

namespace hopper {
namespace {
constexpr double mm = 1e-3;

#define REAL(sec, k, field, def, lo, hi, si, doc) \
  ParamSpec{sec, k, ParamKind::real, def, lo, hi, si, "", doc, [](Scene& s) { return &s.field; }}
#define INT(sec, k, field, def, lo, hi, doc)                                                   \
  ParamSpec{sec, k, ParamKind::integer, def, lo, hi, 1.0, "", doc, nullptr, nullptr, \
            [](Scene& s) { return &s.field; }}
#define BOOL(sec, k, field, def, doc) \
  ParamSpec{sec, k, ParamKind::boolean, def, 0, 1, 1.0, "", doc, nullptr, [](Scene& s) { return &s.field; }}

// What may change between the fill and the run (the outlet, the run, measurements, output):
// left out of the fill hash (fill_hash), so one settled pile serves every such setting.
ParamSpec after_fill(ParamSpec p) {
  p.shapes_pile = false;
  return p;
}

ParamSpec added_later(ParamSpec p) {
  p.written_at_default = false;
  return p;
}

std::int64_t* seed_ref(Scene& s) { return reinterpret_cast<std::int64_t*>(&s.seed); }

const std::array kParams = {
    ParamSpec{"scene", "kind", ParamKind::choice, 0, 0, 1, 1.0, "hopper|free",
              "hopper: the paper's protocol (pour, settle, open, recycle); free: explicit walls and grains only",
              nullptr, nullptr, nullptr,
              [](Scene& s, int v) { s.kind = static_cast<SceneKind>(v); },
              [](const Scene& s) { return static_cast<int>(s.kind); }},
    ParamSpec{"scene", "seed", ParamKind::integer, 1, 0, 9.007199254740992e15, 1.0, "",
              "random seed (fill positions, species order); --seed overrides", nullptr, nullptr, seed_ref},

    REAL("hopper", "width_mm", hopper.width_m, 100, 5, 5000, mm, "W: distance between the side walls"),
    REAL("hopper", "height_mm", hopper.height_m, 450, 10, 20000, mm, "H: side wall height; recycling adds H to y"),
    REAL("hopper", "thickness_mm", hopper.thickness_m, 2, 0.01, 1000, mm, "T: disk thickness (mass = rho pi r^2 T)"),
    REAL("hopper", "baffle_height_mm", hopper.baffle_height_m, 25, 1, 10000, mm, "Hb: height of the outlet baffles"),
    after_fill(REAL("hopper", "outlet_mm", hopper.outlet_m, 30, 0, 5000, mm, "D: outlet size, centred at W/2")),

    REAL("grains", "small_diameter_mm", grains.small_diameter_m, 2.0, 0.01, 1000, mm, "d_S: small grain diameter"),
    REAL("grains", "size_ratio", grains.size_ratio, 1.2, 1.0, 10.0, 1.0, "gamma = d_B / d_S"),
    REAL("grains", "big_mass_fraction", grains.big_mass_fraction, 0.5, 0.0, 1.0, 1.0,
         "X_B: mass of big grains / mass of all grains"),
    REAL("grains", "polydispersity", grains.polydispersity, 0.0, 0.0, 0.3, 1.0,
         "relative half-width of a uniform diameter noise on every grain"),
    REAL("grains", "density_kg_m3", grains.density_kg_m3, 7800, 1, 1e5, 1.0, "rho: grain density"),

    REAL("material", "youngs_modulus_pa", material.youngs_modulus_pa, 1e9, 1e3, 1e13, 1.0, "E of the grains"),
    REAL("material", "poisson_ratio", material.poisson_ratio, 0.3, 0.0, 0.49, 1.0, "nu of the grains"),
    REAL("material", "friction", material.friction, 0.5, 0.0, 100, 1.0, "mu, grain-grain Coulomb friction"),
    REAL("material", "restitution", material.restitution, 0.5, 0.0, 1.0, 1.0,
         "e: normal restitution (enters through beta; e = 0 is fully damped)"),
    REAL("material", "wall_youngs_modulus_pa", material.wall_youngs_modulus_pa, 1e9, 1e3, 1e13, 1.0, "E of the walls"),
    REAL("material", "wall_poisson_ratio", material.wall_poisson_ratio, 0.3, 0.0, 0.49, 1.0, "nu of the walls"),
    REAL("material", "wall_friction", material.wall_friction, 0.5, 0.0, 100, 1.0, "mu, grain-wall Coulomb friction"),

    ParamSpec{"contact", "tangential_stiffness", ParamKind::choice, 0, 0, 1, 1.0, "mindlin|paper",
              "mindlin: S_t = 8 G* sqrt(R* dn); paper: S_t = 8 E* sqrt(R* dn) as printed", nullptr, nullptr, nullptr,
              [](Scene& s, int v) { s.contact.tangential_stiffness = static_cast<TangentialStiffness>(v); },
              [](const Scene& s) { return static_cast<int>(s.contact.tangential_stiffness); }},
    BOOL("contact", "clamp_attractive", contact.clamp_attractive, 0,
         "clamp a net attractive normal force to 0 (changes the restitution; see docs/physics.md)"),

    REAL("gravity", "g_m_s2", gravity.g_m_s2, 9.81, 0, 1000, 1.0, "g"),
    REAL("gravity", "tilt_deg", gravity.tilt_deg, 18, 0, 90, 1.0, "tilt of the hopper plane: g* = g sin(tilt)"),

    // Off (0) by default and not written then: scene hashes of files without them stay.
    added_later(REAL("plate", "friction", plate.friction, 0, 0, 2, 1.0,
         "mu_p: Coulomb friction of every grain on the plate of the tilted cell, F = mu_p m g cos(tilt) against "
         "its velocity (0: off; physics.md §3.1)")),
    added_later(REAL("plate", "spin_friction", plate.spin_friction, -1, -1, 2, 1.0,
         "mu of the plate's torque against a grain's spin, M = (2/3) mu m g cos(tilt) r (a flat disk on the plate; "
         "-1: plate.friction; 0: no spin friction)")),

    REAL("time", "dt_s", time.dt_s, 1e-6, 1e-12, 1e-2, 1.0, "time step"),
    REAL("time", "max_dt_fraction_rayleigh", time.max_dt_fraction_rayleigh, 0.2, 0.001, 1.0, 1.0,
         "stability limit: dt may not exceed this fraction of the Rayleigh time"),
    REAL("time", "min_steps_per_contact", time.min_steps_per_contact, 20, 2, 1e6, 1.0,
         "stability limit: a Hertz contact at the impact speed must last this many steps"),
    REAL("time", "impact_speed_m_s", time.impact_speed_m_s, 0, 0, 1e4, 1.0,
         "largest impact speed for the contact-time limit (0: free fall over the domain height)"),
    BOOL("time", "allow_unstable", time.allow_unstable, 0,
         "run even when dt exceeds the stability limit (trade studies); blow-up detection stays on"),

    REAL("neighbor", "skin_fraction", neighbor.skin_fraction, 0.2, 0.01, 5, 1.0,
         "Verlet skin in units of d_S; the list is rebuilt when a grain moved half of it"),
    INT("neighbor", "sort_interval_builds", neighbor.sort_interval_builds, 20, 0, 1e9,
         "reorder grains along the cell grid every this many list builds (0: never)"),

    REAL("fill", "fill_height_mm", fill.fill_height_m, 425, 1, 1e5, mm, "Hp: height of the pile's free surface (mean column top) where the pour stops"),
    INT("fill", "grain_count", fill.grain_count, 0, 0, 1e8, "number of grains (0: derived from fill_height_mm)"),
    REAL("fill", "fill_packing_estimate", fill.fill_packing_estimate, 0.80, 0.3, 0.91, 1.0,
         "packing fraction assumed for the first pour; later batches top the pile up to fill_height_mm"),
    REAL("fill", "pour_packing_fraction", fill.pour_packing_fraction, 0.45, 0.01, 0.6, 1.0,
         "packing fraction of each random batch poured in above the pile"),
    REAL("fill", "pour_interval_s", fill.pour_interval_s, 0.02, 1e-5, 100, 1.0,
         "time between pour batches (the pour rate)"),
    REAL("fill", "max_time_s", fill.max_time_s, 10, 1e-4, 1e4, 1.0, "give up pouring after this simulated time"),
    added_later(REAL("fill", "rain_band_mm", fill.rain_band_m, 0, 0, 1e5, mm,
         "a rain instead of batches: each pour is a band this thick (0: batches filling the free space above the pile)")),
    added_later(REAL("fill", "drop_height_mm", fill.drop_height_m, 0, 0, 1e5, mm,
         "the rain's release height: each band's bottom this far above the top of the grains at rest (capped by the hopper top)")),
    // -1 (unset, the default, not written): the scene's material; fill hashes of older piles stay.
    added_later(REAL("fill", "friction", fill.friction, -1, -1, 2, 1.0,
         "grain-grain and grain-wall sliding friction during the pour and the settle (-1: material.friction and "
         "material.wall_friction; else in [0, 2], both); the run switches to the material's before the outlet opens")),
    added_later(REAL("fill", "restitution", fill.restitution, -1, -1, 1, 1.0,
         "normal restitution during the pour and the settle (-1: material.restitution; else in [0, 1]); the run "
         "switches to the material's before the outlet opens")),

    REAL("settle", "ke_threshold", settle.ke_threshold, 1e-3, 1e-12, 1e6, 1.0,
         "settled when kinetic energy per grain < this, in units of m_S g* d_S"),
    REAL("settle", "max_time_s", settle.max_time_s, 10, 1e-4, 1e4, 1.0, "give up settling after this simulated time"),
    REAL("settle", "check_interval_s", settle.check_interval_s, 0.005, 1e-6, 10, 1.0, "how often settling is checked"),
    // Not in the fill hash: the same pile either way; only whether a run may use it unsettled.
    added_later(after_fill(BOOL("settle", "allow_unsettled", settle.allow_unsettled, 0,
         "go on with a pile still moving after max_time_s (a warning; false: the fill is an error, exit 3)"))),

    after_fill(REAL("run", "transient_s", run.transient_s, 1.0, 0, 1e5, 1.0, "discarded time after the outlet opens")),
    after_fill(REAL("run", "duration_s", run.duration_s, 5.0, 0, 1e6, 1.0, "measured time after the transient")),
    after_fill(REAL("run", "sample_interval_s", run.sample_interval_s, 0.01, 1e-6, 100, 1.0,
         "time between samples of the measurements (flow-rate time series bin)")),
    after_fill(INT("run", "block_count", run.block_count, 10, 2, 1000, "blocks for block-averaged error bars")),
    after_fill(REAL("run", "max_transient_s", run.max_transient_s, 0, 0, 1e5, 1.0,
         "steady-state detection: while the flow is not steady, extend the transient by transient_s, up to this "
         "(0: a fixed transient)")),
    after_fill(REAL("run", "target_rel_error", run.target_rel_error, 0, 0, 1, 1.0,
         "adaptive run: stop measuring once the relative standard error of target_quantity is below this "
         "(0: measure duration_s; duration_s is then the cap)")),
    after_fill(ParamSpec{"run", "target_quantity", ParamKind::choice, 0, 0, 3, 1.0,
              "outlet_flow.flow_rate|key_area.flow_rate|key_area.packing_fraction|key_area.normal_velocity",
              "the quantity target_rel_error applies to", nullptr, nullptr, nullptr,
              [](Scene& s, int v) { s.run.target_quantity = static_cast<TargetQuantity>(v); },
              [](const Scene& s) { return static_cast<int>(s.run.target_quantity); }}),
    after_fill(REAL("run", "min_duration_s", run.min_duration_s, 0.5, 0, 1e6, 1.0,
         "adaptive run: measure at least this long before stopping on the target")),

    REAL("recycle", "check_interval_s", recycle.check_interval_s, 1e-4, 1e-9, 1, 1.0,
         "how often grains below y = 0 are moved to the top"),

    after_fill(BOOL("clog", "detect", clog.detect, 1,
         "hopper scenes: detect clogs (no outflow for interval_tau, grains at the outlet at rest), record each arch "
         "and avalanche (measurement \"clogging\")")),
    after_fill(REAL("clog", "interval_tau", clog.interval_tau, 20, 1, 1e6, 1.0,
         "a clog: no grain left for this long, in units of tau = sqrt(d_S / g*) (about 26 ms for the paper's grains)")),
    after_fill(REAL("clog", "rest_speed_ratio", clog.rest_speed_ratio, 0.1, 0, 1e3, 1.0,
         "a clog also needs every grain within outlet_radius_d slower than this x sqrt(g* d_S) (0: no rest test)")),
    after_fill(REAL("clog", "outlet_radius_d", clog.outlet_radius_d, 5, 0.5, 1e3, 1.0,
         "the outlet region of the rest test, radius in d_S around the outlet centre (W/2, Hb)")),
    after_fill(ParamSpec{"clog", "unclog", ParamKind::choice, 0, 0, 2, 1.0, "none|remove_arch|kick",
              "after a clog: none (detection only), remove_arch (the arch grains re-enter at the top), kick "
              "(grains near the outlet get an upward velocity)",
              nullptr, nullptr, nullptr, [](Scene& s, int v) { s.clog.unclog = static_cast<Scene::Unclog>(v); },
              [](const Scene& s) { return static_cast<int>(s.clog.unclog); }}),
    after_fill(REAL("clog", "kick_speed_ratio", clog.kick_speed_ratio, 2, 0, 1e3, 1.0,
         "kick: the upward speed given, x sqrt(g* d_S)")),
    after_fill(REAL("clog", "kick_radius_d", clog.kick_radius_d, 4, 0.5, 1e3, 1.0,
         "kick: grains within this many d_S of the outlet centre are kicked")),
    after_fill(REAL("clog", "transient_s", clog.transient_s, 0.1, 0, 1e4, 1.0,
         "after an unclogging action: grains leaving in it count in the avalanche, not in its flow rate")),
    after_fill(INT("clog", "avalanches", clog.avalanches, 0, 0, 1e9,
        "stop measuring after this many completed avalanches (0: no limit; run.duration_s stays the cap)")),
    after_fill(REAL("clog", "target_rel_error", clog.target_rel_error, 0, 0, 1, 1.0,
         "stop measuring once the mean avalanche size is known to this relative error (95 % CI half-width / mean; "
         "0: off; at least 10 avalanches)")),

    REAL("safety", "max_overlap_fraction", safety.max_overlap_fraction, 0.2, 0.001, 1, 1.0,
         "stop when an overlap exceeds this fraction of the smaller radius"),
    REAL("safety", "max_speed_m_s", safety.max_speed_m_s, 0, 0, 1e6, 1.0,
         "stop when a grain is faster (0: 10 x the free-fall speed over the domain plus initial speeds)"),
    REAL("safety", "check_interval_s", safety.check_interval_s, 1e-4, 1e-9, 10, 1.0, "how often blow-up is checked"),

    after_fill(REAL("output", "snapshot_interval_s", output.snapshot_interval_s, 0.5, 0, 1e6, 1.0,
         "time between particle snapshots (0: none)")),
    after_fill(REAL("output", "checkpoint_interval_s", output.checkpoint_interval_s, 0.5, 0, 1e6, 1.0,
         "simulated time between checkpoints of a run (0: none); `hopper run --resume` continues from the last")),
    after_fill(BOOL("output", "csv", output.csv, 1, "write snapshots as CSV")),
    after_fill(BOOL("output", "vtp", output.vtp, 1, "write snapshots as VTK PolyData (.vtp) for ParaView")),
    after_fill(REAL("output", "dense_snapshot_from_s", output.dense_snapshot_from_s, 0, 0, 1e6, 1.0,
         "start of a window of denser snapshots, in time since the outlet opened (from = to: no window)")),
    after_fill(REAL("output", "dense_snapshot_to_s", output.dense_snapshot_to_s, 0, 0, 1e6, 1.0,
         "end of the dense-snapshot window, in time since the outlet opened")),
    after_fill(REAL("output", "dense_snapshot_interval_s", output.dense_snapshot_interval_s, 0.005, 1e-9, 1e6, 1.0,
         "time between snapshots inside the dense window (they fall on samples: at most one per run.sample_interval_s)")),

    REAL("box2d", "length_scale", box2d.length_scale, 300, 50, 2000, 1.0,
         "Box2D lengths = physical lengths x this (Box2D is tuned for 0.1-10 m bodies); g* kept"),
    REAL("box2d", "dt_s", box2d.dt_s, 2e-4, 1e-7, 1e-3, 1.0,
         "Box2D physical time step (before scaling); 5e-4 is 2x faster within ~2 sigma of the flow rate"),
    INT("box2d", "substeps", box2d.substeps, 1, 1, 100, "Box2D world steps per time step"),
    INT("box2d", "velocity_iterations", box2d.velocity_iterations, 8, 1, 1000, "Box2D velocity iterations"),
    INT("box2d", "position_iterations", box2d.position_iterations, 3, 1, 1000, "Box2D position iterations"),

    after_fill(BOOL("measure", "key_area", measure.key_area, 1,
         "measure the key area (paper Eq. 5, Fig. 7): packing, normal velocity, flow rate and their angular profiles")),
    after_fill(REAL("measure", "key_area_width_ds", measure.key_area_width_ds, 2, 0.1, 100, 1.0,
         "sigma: radial width of the key area (inner radius D/2), in units of d_S")),
    after_fill(INT("measure", "key_area_sectors", measure.key_area_sectors, 18, 1, 360,
        "N: equal angular sectors of the key area over theta in [0, 180] deg (angular profiles)")),
    after_fill(BOOL("measure", "fields", measure.fields, 1,
         "time-averaged grids of packing, velocity and contact force over the hopper (RUN_DIR/fields.bin)")),
    after_fill(REAL("measure", "field_cell_mm", measure.field_cell_m, 2.0, 0.05, 1000, mm, "side of the square grid cells")),
    added_later(after_fill(ParamSpec{"measure", "force_scalar", ParamKind::choice, 0, 0, 1, 1.0,
              "mean_grain_contact|sum_all_contacts",
              "the force map's per-grain scalar, / (m_S g*): mean_grain_contact (the paper's: the mean magnitude of "
              "the grain's grain-grain contact forces, walls left out, 0 without one), sum_all_contacts (the sum of "
              "all its contact-force magnitudes, walls included; before issue 18)",
              nullptr, nullptr, nullptr,
              [](Scene& s, int v) { s.measure.force_scalar = static_cast<ForceScalar>(v); },
              [](const Scene& s) { return static_cast<int>(s.measure.force_scalar); }})),
    after_fill(BOOL("measure", "columns", measure.columns, 1,
         "vertical-velocity profiles in the columns A..E above the baffles and the critical height H_c (paper Fig. 8)")),
    after_fill(REAL("measure", "column_width_mm", measure.column_width_m, 5, 0.1, 1000, mm, "width of each column")),
    after_fill(REAL("measure", "column_height_mm", measure.column_height_m, 150, 0.1, 1e5, mm,
         "height of the columns above the baffles")),
    after_fill(REAL("measure", "column_cell_mm", measure.column_cell_m, 5, 0.1, 1000, mm, "height of the cells of a column")),
    after_fill(REAL("measure", "column_a_mm", measure.column_centre_m[0], 40, 0, 1e4, mm,
         "centre of columns A, A' from the hopper axis (mirrored left and right)")),
    after_fill(REAL("measure", "column_b_mm", measure.column_centre_m[1], 30, 0, 1e4, mm, "centre of columns B, B' from the axis")),
    after_fill(REAL("measure", "column_c_mm", measure.column_centre_m[2], 20, 0, 1e4, mm, "centre of columns C, C' from the axis")),
    after_fill(REAL("measure", "column_d_mm", measure.column_centre_m[3], 10, 0, 1e4, mm, "centre of columns D, D' from the axis")),
    after_fill(REAL("measure", "column_e_mm", measure.column_centre_m[4], 0, 0, 1e4, mm,
         "centre of column E from the axis (0: on the axis, a single column)")),
    after_fill(REAL("measure", "critical_height_threshold", measure.critical_height_threshold, 0.1, 1e-6, 100, 1.0,
         "H_c: below it, v_y in columns E and B differ by more than this fraction of v_y in E")),

    added_later(after_fill(BOOL("measure", "structure", measure.structure, 0,
         "bond-orientational order psi_6 and coordination number Z of the pile and, per sample, of the bulk and the key area"))),

    REAL("domain", "xmin_mm", domain.xmin_m, 0, -1e6, 1e6, mm, "free scenes: domain box (all four 0: derived)"),
    REAL("domain", "xmax_mm", domain.xmax_m, 0, -1e6, 1e6, mm, "free scenes: domain box"),
    REAL("domain", "ymin_mm", domain.ymin_m, 0, -1e6, 1e6, mm, "free scenes: domain box"),
    REAL("domain", "ymax_mm", domain.ymax_m, 0, -1e6, 1e6, mm, "free scenes: domain box"),
};
#undef REAL
#undef INT
#undef BOOL
}  // namespace

std::span<const ParamSpec> scene_params() { return kParams; }

bool section_shapes_pile(std::string_view section) {
  for (const auto& p : kParams)
    if (p.section == section && p.shapes_pile) return true;
  return false;
}

const ParamSpec* find_param(std::string_view section, std::string_view key) {
  for (const auto& p : kParams)
    if (p.section == section && p.key == key) return &p;
  return nullptr;
}

int choice_index(const ParamSpec& p, std::string_view name) {
  int i = 0;
  for (std::string_view rest = p.choices; !rest.empty(); ++i) {
    const auto bar = rest.find('|');
    if (rest.substr(0, bar) == name) return i;
    rest = bar == std::string_view::npos ? std::string_view{} : rest.substr(bar + 1);
  }
  return -1;
}

std::string_view choice_name(const ParamSpec& p, int i) {
  std::string_view rest = p.choices;
  for (int k = 0; k < i; ++k) rest = rest.substr(rest.find('|') + 1);
  return rest.substr(0, rest.find('|'));
}

double param_value(const ParamSpec& p, const Scene& s) {
  auto& m = const_cast<Scene&>(s);  // accessors are shared by reader and writer
  switch (p.kind) {
    case ParamKind::real: return *p.real(m) / p.to_si;
    case ParamKind::integer: return static_cast<double>(*p.integer(m));
    case ParamKind::boolean: return *p.boolean(m) ? 1.0 : 0.0;
    case ParamKind::choice: return p.get_choice(s);
  }
  return 0;
}

void set_param(const ParamSpec& p, Scene& s, double v) {
  switch (p.kind) {
    case ParamKind::real: *p.real(s) = v * p.to_si; break;
    case ParamKind::integer: *p.integer(s) = static_cast<std::int64_t>(std::llround(v)); break;
    case ParamKind::boolean: *p.boolean(s) = v != 0; break;
    case ParamKind::choice: p.set_choice(s, static_cast<int>(v)); break;
  }
}

Scene default_scene() {
  Scene s;
  for (const auto& p : kParams) set_param(p, s, p.def);
  return s;
}

}  // namespace hopper
