// Quantities derived once from a Scene: pair materials, masses, and the stability limits
// of physics.md §4 (Rayleigh time, Hertz contact time).
#pragma once
#include <string>

#include "contact_law.hpp"
#include "scene.hpp"

namespace hopper {

PairMaterial grain_grain_material(const Scene& s);
PairMaterial grain_wall_material(const Scene& s);

double disk_mass(const Scene& s, double radius);  // rho pi r^2 T, kg
double rayleigh_time(const Scene& s);             // of the smallest grain, s
// Hertz contact duration for F = (4/3) E* sqrt(R*) dn^{3/2} at impact speed v (e = 1), s.
double hertz_contact_time(double e_star, double r_eff, double m_eff, double v);
double impact_speed(const Scene& s);              // the bound used for the contact-time limit, m/s

// The Hertz contact time (at the impact-speed bound) of every contact type the scene can
// have: the smallest and largest grains with each other and with a flat wall (infinite mass,
// R* = R). physics.md §4: for 2D disks (m ~ R^2) the shortest grain pair is always the two
// smallest (m*^2/R* of radii R <= gR is R^3 g^3 (1 + g)/(1 + g^2)^2, >= its g = 1 value 1/2),
// but a wall stiffer than E* sqrt(2) of the grain pair makes the small grain-wall contact
// shorter still.
struct ContactTimes {
  double small_small_s, small_big_s, big_big_s, small_wall_s, big_wall_s;
  double shortest_s;
  std::string shortest;  // "small-small", "small-wall", ...
};
ContactTimes contact_times(const Scene& s);

struct StabilityReport {
  double rayleigh_time_s, contact_time_s, dt_limit_s, dt_fraction_rayleigh;
  std::string limiting;  // which rule sets dt_limit_s
  bool ok;               // dt <= dt_limit
  std::string message;   // says the limit and the key to change
};
StabilityReport stability(const Scene& s);

}  // namespace hopper
