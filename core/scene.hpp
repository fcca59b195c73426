// The validated scene: every parameter of physics.md §1-5 in SI units.
// A Scene is produced only by scene_reader (TOML -> validated Scene) or by
// default_scene(); engines and measurements never see unvalidated input.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hopper {

enum class TangentialStiffness { mindlin, paper };  // physics.md §3: S_t = 8 G* sqrt(R* dn) | 8 E* sqrt(R* dn)
enum class SceneKind { hopper, free };
// The force map's per-grain scalar (measure/fields.hpp, physics.md §6.4): the mean magnitude of
// the grain's grain-grain contact forces (the paper's, default) | the sum over all its contacts.
enum class ForceScalar { mean_grain_contact, sum_all_contacts };
// The quantities an adaptive run can aim at (run.target_quantity, in the order of its
// choices in core/scene_params.cpp): a series an observer keeps (Observer::series_data).
enum class TargetQuantity { outlet_flow_rate, key_area_flow_rate, key_area_packing_fraction, key_area_normal_velocity };
struct TargetSeries {
  const char* observer;
  const char* series;
};
inline constexpr TargetSeries kTargetSeries[] = {{"outlet_flow", "flow_rate"},
                                                 {"key_area", "flow_rate"},
                                                 {"key_area", "packing_fraction"},
                                                 {"key_area", "normal_velocity"}};
inline constexpr const TargetSeries& target_series(TargetQuantity q) { return kTargetSeries[static_cast<int>(q)]; }

struct Segment {  // a wall: line segment, contact on both faces and at the end points
  double x0_m, y0_m, x1_m, y1_m;
};

struct GrainInit {  // an explicit initial grain (validation scenes)
  double x_m, y_m, vx_m_s, vy_m_s, omega_rad_s, diameter_m;
};

struct Scene {
  std::string source;  // file path, for messages and results
  SceneKind kind = SceneKind::hopper;
  std::uint64_t seed = 1;

  struct Hopper {
    double width_m, height_m, thickness_m, baffle_height_m, outlet_m;
  } hopper;
  struct Grains {
    double small_diameter_m, size_ratio, big_mass_fraction, polydispersity, density_kg_m3;
  } grains;
  struct Material {
    double youngs_modulus_pa, poisson_ratio, friction, restitution;
    double wall_youngs_modulus_pa, wall_poisson_ratio, wall_friction;
  } material;
  struct Contact {
    TangentialStiffness tangential_stiffness;
    bool clamp_attractive;
  } contact;
  struct Gravity {
    double g_m_s2, tilt_deg;
    double effective() const;  // g* = g sin(tilt)
    double normal() const;     // g cos(tilt): a grain's load on the cell's plate per unit mass (physics.md §3.1)
  } gravity;
  // Friction of each grain against the plate of the tilted cell (physics.md §3.1); 0: off.
  struct Plate {
    double friction;       // mu_p: sliding, F = mu_p m g cos(tilt) against the velocity
    double spin_friction;  // mu for the spin torque M = (2/3) mu m g cos(tilt) r; < 0: plate.friction
    double spin() const { return spin_friction < 0 ? friction : spin_friction; }
    bool on() const { return friction > 0 || spin() > 0; }
  } plate;
  struct Time {
    double dt_s, max_dt_fraction_rayleigh, min_steps_per_contact, impact_speed_m_s;
    bool allow_unstable;
  } time;
  struct Neighbor {
    double skin_fraction;  // Verlet skin in units of the small diameter
    std::int64_t sort_interval_builds;  // counts are integers (the reader refuses a fraction)
  } neighbor;
  struct Fill {
    double fill_height_m, fill_packing_estimate, pour_packing_fraction, pour_interval_s, max_time_s;
    // The rain (rain_band_m > 0): thin bands released at drop_height_m above the pile's
    // surface instead of the batches that fill the free space (run/pour.cpp).
    double rain_band_m = 0, drop_height_m = 0;
    // Contact properties during the pour and the settle (physics.md §5); < 0 (-1): the material's.
    // The run switches to the material's values before the outlet opens (run/fill_material.hpp).
    double friction = -1, restitution = -1;
    bool friction_set() const { return friction >= 0; }
    bool restitution_set() const { return restitution >= 0; }
    std::int64_t grain_count;  // 0: derived from fill_height_m
  } fill;
  struct Settle {
    double ke_threshold;  // kinetic energy per grain, units of m_S g* d_S
    double max_time_s, check_interval_s;
    bool allow_unsettled;  // a pile still moving after max_time_s: go on (warning) instead of an error
  } settle;
  struct Run {
    double transient_s, duration_s, sample_interval_s;
    std::int64_t block_count;
    double max_transient_s;    // > transient_s: extend the transient until the flow is steady
    double target_rel_error;   // > 0: stop measuring once the target quantity's error is this small
    TargetQuantity target_quantity;
    double min_duration_s;     // measure at least this long before stopping on the target
  } run;
  struct Recycle {
    double check_interval_s;
  } recycle;
  // Clogging (physics.md §6.6, measure/clogging.hpp): detection, the unclogging action, avalanche counts.
  enum class Unclog : int { none, remove_arch, kick };
  struct Clog {
    bool detect;              // hopper scenes: detect clogs and record arches and avalanches
    double interval_tau;      // a clog: no grain left for this long, in tau = sqrt(d_S / g*)
    double rest_speed_ratio;  // ... and grains near the outlet slower than this x sqrt(g* d_S)
    double outlet_radius_d;   // "near the outlet": within this many d_S of its centre
    Unclog unclog;
    double kick_speed_ratio, kick_radius_d;  // kick: upward speed (x sqrt(g* d_S)) within this radius (d_S)
    double transient_s;       // after an unclogging action: its grains kept out of flow rates
    std::int64_t avalanches;  // stop measuring after this many completed avalanches (0: no limit)
    double target_rel_error;  // stop once <s> is known to this relative error (0: off)
  } clog;
  struct Safety {
    double max_overlap_fraction, max_speed_m_s, check_interval_s;
  } safety;
  struct Output {
    double snapshot_interval_s;    // 0: none
    double checkpoint_interval_s;  // simulated time between checkpoints (0: none)
    bool csv, vtp;
    // A window of denser snapshots (movies of an event), in time since the outlet opened;
    // from = to = 0: off.
    double dense_snapshot_from_s, dense_snapshot_to_s, dense_snapshot_interval_s;
    bool dense_window_on() const { return dense_snapshot_to_s > dense_snapshot_from_s; }
    // The next snapshot time after one at `since_open_s` (both in time since the outlet
    // opened): the dense interval inside the window, the ordinary one elsewhere, and never
    // stepping over the window's start. Infinity: no more snapshots.
    double next_snapshot_s(double since_open_s) const {
      const bool dense = dense_window_on();
      if (dense && since_open_s + 1e-12 >= dense_snapshot_from_s && since_open_s + 1e-12 < dense_snapshot_to_s)
        return since_open_s + dense_snapshot_interval_s;
      const double next = snapshot_interval_s > 0 ? since_open_s + snapshot_interval_s : HUGE_VAL;
      return dense && since_open_s < dense_snapshot_from_s ? std::min(next, dense_snapshot_from_s) : next;
    }
  } output;
  struct Box2d {  // the rigid-body baseline (physics.md §7); lengths are multiplied by length_scale inside Box2D
    double length_scale, dt_s;
    std::int64_t substeps, velocity_iterations, position_iterations;
  } box2d;
  struct Measure {  // which measurements a hopper run makes, and their geometry (physics.md §6)
    bool key_area;
    double key_area_width_ds;        // sigma in units of d_S
    std::int64_t key_area_sectors;   // N angular sectors over [0, pi]
    bool fields;
    double field_cell_m;
    ForceScalar force_scalar;        // the force map's per-grain scalar
    bool columns;
    double column_width_m, column_height_m, column_cell_m;
    double column_centre_m[5];       // A..E, distance of each column's centre from the hopper axis
    double critical_height_threshold;  // relative |v_E - v_B| / |v_E| defining H_c
    bool structure;                  // psi_6 and coordination (measure/pile_structure.hpp)
  } measure;
  struct Domain {  // free scenes: the box grains must stay in (0 extent: derived)
    double xmin_m, xmax_m, ymin_m, ymax_m;
  } domain;

  // A documented reduction of another scene file (its [reduction] table, docs/scene.md):
  // what it changes against that file and the bias measured for it, so that every run of
  // it says so (run/reduction_note.hpp). Not part of the canonical TOML: the physics is the
  // keys, and the scene hash of a reduced file equals that of the full file with the same
  // keys set by --set.
  struct Reduction {
    std::string of;                      // the full scene file, as resolved from the reducing file
    std::vector<std::string> changed_keys;  // "fill.fill_height_mm", ...: this file against `of`
    std::vector<std::string> changes;    // "fill.fill_height_mm: 425 -> 175", one per changed key
    TargetQuantity quantity;             // what the bias was measured on
    double bias_lo_pct, bias_hi_pct;     // measured against `of`: 100 (reduced - full) / full
    std::string measured, source;        // how it was measured; where it is documented
    std::vector<std::string> overridden; // changed keys that --set changed again (the bias may not apply)
  };
  std::optional<Reduction> reduction;

  std::vector<Segment> walls;      // explicit walls, in addition to the hopper's
  std::vector<GrainInit> grains_init;  // explicit grains (inline or CSV)
  std::string grains_csv;          // path as given, for results

  // Derived, all from the fields above.
  double small_radius() const { return 0.5 * grains.small_diameter_m; }
  double big_diameter() const { return grains.small_diameter_m * grains.size_ratio; }
  double small_mass() const;  // m_S = rho pi r^2 T
  double max_diameter() const;
  // The smallest grain the scene can hold: of the explicit grains of a free scene, else
  // d_S (1 - polydispersity).
  double min_diameter() const;
};

Scene default_scene();  // the defaults table applied to an empty file

}  // namespace hopper
