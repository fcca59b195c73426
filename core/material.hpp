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

struct StabilityReport {
  double rayleigh_time_s, contact_time_s, dt_limit_s, dt_fraction_rayleigh;
  std::string limiting;  // which rule sets dt_limit_s
  bool ok;               // dt <= dt_limit
  std::string message;   // says the limit and the key to change
};
StabilityReport stability(const Scene& s);

}  // namespace hopper
