#include "run/derived.hpp"

#include <algorithm>
#include <cmath>

#include "core/material.hpp"
#include "core/rng.hpp"
#include "measure/beverloo_fit.hpp"
#include "run/mixture.hpp"

namespace hopper {

std::vector<Derived> derived_quantities(const Scene& s) {
  std::vector<Derived> d;
  const auto st = stability(s);
  const auto gg = grain_grain_material(s);
  const double gs = s.gravity.effective();
  d.push_back({"g_star", gs, "m/s^2", "effective gravity g sin(tilt)"});
  d.push_back({"m_small", s.small_mass(), "kg", "mass of a small grain, rho pi r^2 T"});
  d.push_back({"m_big", disk_mass(s, 0.5 * s.big_diameter()), "kg", "mass of a big grain"});
  d.push_back({"E_star", gg.e_star, "Pa", "grain-grain effective modulus"});
  d.push_back({"G_star", gg.g_star, "Pa", "grain-grain effective shear modulus (Mindlin)"});
  d.push_back({"beta", beta_of_restitution(s.material.restitution), "", "damping parameter from e"});
  d.push_back({"rayleigh_time", st.rayleigh_time_s, "s", "Rayleigh time of the smallest grain"});
  d.push_back({"contact_time", st.contact_time_s, "s", "shortest Hertz contact time (two small grains unless stiff walls) at the impact speed"});
  d.push_back({"impact_speed", impact_speed(s), "m/s", "impact-speed bound for the contact time"});
  d.push_back({"dt_limit", st.dt_limit_s, "s", "stability limit on time.dt_s"});
  d.push_back({"dt_fraction_rayleigh", st.dt_fraction_rayleigh, "", "time.dt_s / Rayleigh time"});
  d.push_back({"steps_per_contact", st.contact_time_s / s.time.dt_s, "", "time steps in one contact"});
  const CostEstimate cost = estimated_cost(s);
  const double n = cost.grains;
  double particle_steps = 0;
  if (s.kind == SceneKind::hopper) {
    Rng rng(s.seed);
    const auto plan = plan_mixture(s, rng);
    const auto c = count_poured(plan, std::size_t(plan.estimated_count));
    d.push_back({"grains_small_estimated", double(c.n_small), "", "small grains to reach the fill height (estimate)"});
    d.push_back({"grains_big_estimated", double(c.n_big), "", "big grains to reach the fill height (estimate)"});
    d.push_back({"mass_fraction_big", c.mass_fraction_big, "", "X_B of that pour"});
    d.push_back({"outlet_over_mean_diameter",
                 s.hopper.outlet_m / (s.grains.big_mass_fraction * s.big_diameter() +
                                      (1 - s.grains.big_mass_fraction) * s.grains.small_diameter_m),
                 "", "D / d_m, d_m = X_B d_B + (1 - X_B) d_S"});
    const bool adaptive = s.run.target_rel_error > 0;
    d.push_back({"estimated_simulated_time", cost.sim_s_cap, "s",
                 adaptive ? "pour + settle (estimate) + transient + measured up to the cap run.duration_s"
                          : "pour + settle (estimate) + transient + measured"});
    particle_steps = n * cost.sim_s_cap / s.time.dt_s;
    d.push_back({"estimated_particle_steps", particle_steps, "", "grains x steps, whole protocol"});
    if (adaptive) {
      const ExpectedStop e = expected_stop(s);
      if (std::isfinite(e.measured_s)) {
        d.push_back({"expected_outflow", e.grains_per_s, "1/s", "grains per second, 2D Beverloo (estimate)"});
        d.push_back({"expected_measured_time", e.measured_s, "s", "adaptive stop on the target error (estimate)"});
        d.push_back({"expected_wall_s_1_thread", cost.particle_steps() / kParticleStepsPerS, "s",
                     "to the expected stop, at 3e7 particle-steps/s (estimate)"});
      }
    }
  } else {
    particle_steps = n * cost.sim_s_cap / s.time.dt_s;
    d.push_back({"estimated_particle_steps", particle_steps, "", "grains x steps"});
  }
  d.push_back({"grains", n, "", "grains in the scene"});
  d.push_back({"estimated_wall_s_1_thread", particle_steps / kParticleStepsPerS, "s",
               s.run.target_rel_error > 0 ? "at the cap, at 3e7 particle-steps/s" : "at 3e7 particle-steps/s"});
  return d;
}

CostEstimate estimated_cost(const Scene& s, std::string_view engine) {
  CostEstimate c;
  c.dt_s = engine == "box2d" ? s.box2d.dt_s / double(std::max<std::int64_t>(1, s.box2d.substeps)) : s.time.dt_s;
  c.grains = double(s.grains_init.size());
  if (s.kind != SceneKind::hopper) {
    c.sim_s_cap = c.sim_s_expected = s.run.duration_s;
    return c;
  }
  Rng rng(s.seed);
  c.grains = double(plan_mixture(s, rng).estimated_count);
  // Pour + settle: about the free-fall time over the hopper height per 40 % band, and as much again to settle.
  const double fall = std::sqrt(2 * 0.4 * s.hopper.height_m / s.gravity.effective());
  c.fill_s = 2.0 * fall / 0.4 * 0.5;
  c.sim_s_cap = c.fill_s + s.run.transient_s + s.run.duration_s;
  c.sim_s_expected = c.sim_s_cap;
  if (s.run.target_rel_error > 0)
    if (const ExpectedStop e = expected_stop(s); std::isfinite(e.measured_s))
      c.sim_s_expected = c.sim_s_cap - s.run.duration_s + e.measured_s;
  return c;
}

ExpectedStop expected_stop(const Scene& s) {
  ExpectedStop e;
  const TargetQuantity q = s.run.target_quantity;
  if (s.kind != SceneKind::hopper || !(s.run.target_rel_error > 0) ||
      (q != TargetQuantity::outlet_flow_rate && q != TargetQuantity::key_area_flow_rate))
    return e;
  Rng rng(s.seed);
  const auto plan = plan_mixture(s, rng);
  const auto c = count_poured(plan, std::size_t(plan.estimated_count));
  const double a_small = M_PI * s.small_radius() * s.small_radius();
  const double a_big = a_small * s.grains.size_ratio * s.grains.size_ratio;
  const double count = double(c.n_small + c.n_big);
  const double a_mean = count > 0 ? (double(c.n_small) * a_small + double(c.n_big) * a_big) / count : a_small;
  const double d_m = mass_mean_diameter(s.grains.big_mass_fraction, s.grains.small_diameter_m, s.big_diameter());
  const double open = s.hopper.outlet_m - kExpectedBeverlooK * d_m;
  e.grains_per_s = open > 0 ? kExpectedBeverlooC * std::sqrt(s.gravity.effective()) * std::pow(open, 1.5) / a_mean : 0;
  const double t = e.grains_per_s > 0 ? std::pow(kExpectedFano / s.run.target_rel_error, 2) / e.grains_per_s : HUGE_VAL;
  e.measured_s = std::clamp(t, std::min(s.run.min_duration_s, s.run.duration_s), s.run.duration_s);
  return e;
}

}  // namespace hopper
