#include "material.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace hopper {
namespace {
PairMaterial make(const Scene& s, double e_i, double nu_i, double e_j, double nu_j, double mu) {
  PairMaterial m{};
  m.e_star = 1.0 / ((1 - nu_i * nu_i) / e_i + (1 - nu_j * nu_j) / e_j);
  m.g_star = 1.0 / (2 * (2 - nu_i) * (1 + nu_i) / e_i + 2 * (2 - nu_j) * (1 + nu_j) / e_j);
  m.st_modulus = 8.0 * (s.contact.tangential_stiffness == TangentialStiffness::mindlin ? m.g_star : m.e_star);
  m.damp = -2.0 * std::sqrt(5.0 / 6.0) * beta_of_restitution(s.material.restitution);
  m.mu = mu;
  m.clamp_attractive = s.contact.clamp_attractive;
  return m;
}
}  // namespace

double beta_of_restitution(double e) {
  if (e <= 0.0) return -1.0;
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

PairMaterial grain_grain_material(const Scene& s) {
  const auto& m = s.material;
  return make(s, m.youngs_modulus_pa, m.poisson_ratio, m.youngs_modulus_pa, m.poisson_ratio, m.friction);
}

PairMaterial grain_wall_material(const Scene& s) {
  const auto& m = s.material;
  return make(s, m.youngs_modulus_pa, m.poisson_ratio, m.wall_youngs_modulus_pa, m.wall_poisson_ratio,
              m.wall_friction);
}

double disk_mass(const Scene& s, double r) {
  return s.grains.density_kg_m3 * std::numbers::pi * r * r * s.hopper.thickness_m;
}

double rayleigh_time(const Scene& s) {
  const double r = 0.5 * s.min_diameter();
  const double nu = s.material.poisson_ratio;
  const double g_mod = s.material.youngs_modulus_pa / (2 * (1 + nu));
  return std::numbers::pi * r * std::sqrt(s.grains.density_kg_m3 / g_mod) / (0.1631 * nu + 0.8766);
}

double hertz_contact_time(double e_star, double r_eff, double m_eff, double v) {
  // dn_max from energy balance (1/2) m* v^2 = (8/15) E* sqrt(R*) dn_max^{5/2};
  // t_c = 2.94328 dn_max / v (the integral of the Hertz oscillator).
  const double k = (4.0 / 3.0) * e_star * std::sqrt(r_eff);
  const double dmax = std::pow(5.0 * m_eff * v * v / (4.0 * k), 0.4);
  static const double c = 2.0 * std::sqrt(std::numbers::pi) * std::tgamma(1.4) / std::tgamma(0.9);
  return c * dmax / v;
}

double impact_speed(const Scene& s) {
  if (s.time.impact_speed_m_s > 0) return s.time.impact_speed_m_s;
  double h = s.hopper.height_m;
  double v0 = 0;
  if (s.kind == SceneKind::free) {
    double ymin = 1e300, ymax = -1e300;
    for (const auto& g : s.grains_init) {
      ymin = std::min(ymin, g.y_m), ymax = std::max(ymax, g.y_m);
      v0 = std::max(v0, std::hypot(g.vx_m_s, g.vy_m_s));
    }
    for (const auto& w : s.walls) ymin = std::min({ymin, w.y0_m, w.y1_m});
    h = std::max(ymax - ymin, s.small_radius());
  }
  return std::max(std::sqrt(v0 * v0 + 2 * s.gravity.effective() * h), 0.01);
}

ContactTimes contact_times(const Scene& s) {
  const double v = impact_speed(s);
  const double rs = 0.5 * s.min_diameter(), rb = 0.5 * s.max_diameter();
  const double ms = disk_mass(s, rs), mb = disk_mass(s, rb);
  const double egg = grain_grain_material(s).e_star, egw = grain_wall_material(s).e_star;
  ContactTimes c{};
  c.small_small_s = hertz_contact_time(egg, 0.5 * rs, 0.5 * ms, v);
  c.small_big_s = hertz_contact_time(egg, rs * rb / (rs + rb), ms * mb / (ms + mb), v);
  c.big_big_s = hertz_contact_time(egg, 0.5 * rb, 0.5 * mb, v);
  c.small_wall_s = hertz_contact_time(egw, rs, ms, v);  // a flat wall of infinite mass
  c.big_wall_s = hertz_contact_time(egw, rb, mb, v);
  const std::pair<double, const char*> all[] = {{c.small_small_s, "small-small"}, {c.small_big_s, "small-big"},
                                                {c.big_big_s, "big-big"},         {c.small_wall_s, "small-wall"},
                                                {c.big_wall_s, "big-wall"}};
  const auto* best = &all[0];
  for (const auto& e : all)
    if (e.first < best->first) best = &e;
  c.shortest_s = best->first, c.shortest = best->second;
  return c;
}

StabilityReport stability(const Scene& s) {
  StabilityReport r{};
  r.rayleigh_time_s = rayleigh_time(s);
  // The shortest contact of any type (contact_times: two smallest grains unless the walls
  // are much stiffer than the grains, physics.md §4).
  const ContactTimes ct = contact_times(s);
  r.contact_time_s = ct.shortest_s;
  const double lim_r = s.time.max_dt_fraction_rayleigh * r.rayleigh_time_s;
  const double lim_c = r.contact_time_s / s.time.min_steps_per_contact;
  r.dt_limit_s = std::min(lim_r, lim_c);
  r.limiting = lim_r <= lim_c ? fmt::format("time.max_dt_fraction_rayleigh = {:g} of the Rayleigh time {:.4g} s",
                                            s.time.max_dt_fraction_rayleigh, r.rayleigh_time_s)
                              : fmt::format("time.min_steps_per_contact = {:g} steps in a {} Hertz contact of {:.4g} s "
                                            "at impact speed {:.3g} m/s",
                                            s.time.min_steps_per_contact, ct.shortest, r.contact_time_s,
                                            impact_speed(s));
  r.dt_fraction_rayleigh = s.time.dt_s / r.rayleigh_time_s;
  r.ok = s.time.dt_s <= r.dt_limit_s * (1 + 1e-12);
  r.message = r.ok ? ""
                   : fmt::format("{}: time.dt_s: {:g} s exceeds the stability limit {:.4g} s (set by {}); lower "
                                 "time.dt_s, or set time.allow_unstable = true to run anyway",
                                 s.source, s.time.dt_s, r.dt_limit_s, r.limiting);
  return r;
}

}  // namespace hopper
