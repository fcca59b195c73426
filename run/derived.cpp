#include "run/derived.hpp"

#include <cmath>

#include "core/material.hpp"
#include "core/rng.hpp"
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
  d.push_back({"contact_time", st.contact_time_s, "s", "Hertz contact time of two small grains at the impact speed"});
  d.push_back({"impact_speed", impact_speed(s), "m/s", "impact-speed bound for the contact time"});
  d.push_back({"dt_limit", st.dt_limit_s, "s", "stability limit on time.dt_s"});
  d.push_back({"dt_fraction_rayleigh", st.dt_fraction_rayleigh, "", "time.dt_s / Rayleigh time"});
  d.push_back({"steps_per_contact", st.contact_time_s / s.time.dt_s, "", "time steps in one contact"});
  double n = double(s.grains_init.size()), particle_steps = 0;
  if (s.kind == SceneKind::hopper) {
    Rng rng(s.seed);
    const auto plan = plan_mixture(s, rng);
    const auto c = count_poured(plan, std::size_t(plan.estimated_count));
    n = double(plan.estimated_count);
    d.push_back({"grains_small_estimated", double(c.n_small), "", "small grains to reach the fill height (estimate)"});
    d.push_back({"grains_big_estimated", double(c.n_big), "", "big grains to reach the fill height (estimate)"});
    d.push_back({"mass_fraction_big", c.mass_fraction_big, "", "X_B of that pour"});
    d.push_back({"outlet_over_mean_diameter",
                 s.hopper.outlet_m / (s.grains.big_mass_fraction * s.big_diameter() +
                                      (1 - s.grains.big_mass_fraction) * s.grains.small_diameter_m),
                 "", "D / d_m, d_m = X_B d_B + (1 - X_B) d_S"});
    // Pour + settle: about the free-fall time over the hopper height per 40 % band, and as much again to settle.
    const double fall = std::sqrt(2 * 0.4 * s.hopper.height_m / gs);
    const double sim_t = 2.0 * fall / 0.4 * 0.5 + s.run.transient_s + s.run.duration_s;
    d.push_back({"estimated_simulated_time", sim_t, "s", "pour + settle (estimate) + transient + measured"});
    particle_steps = n * sim_t / s.time.dt_s;
    d.push_back({"estimated_particle_steps", particle_steps, "", "grains x steps, whole protocol"});
  } else {
    particle_steps = n * s.run.duration_s / s.time.dt_s;
    d.push_back({"estimated_particle_steps", particle_steps, "", "grains x steps"});
  }
  d.push_back({"grains", n, "", "grains in the scene"});
  // 3e7 particle-steps/s per thread: the default scene measured on the development machine (README).
  d.push_back({"estimated_wall_s_1_thread", particle_steps / 3e7, "s", "at 3e7 particle-steps/s"});
  return d;
}

}  // namespace hopper
