#include "run/fill_material.hpp"

namespace hopper {

ContactMaterial fill_material(const Scene& s) {
  ContactMaterial m = scene_material(s);
  if (s.fill.friction_set()) m.friction = m.wall_friction = s.fill.friction;
  if (s.fill.restitution_set()) m.restitution = s.fill.restitution;
  return m;
}

ContactMaterial scene_material(const Scene& s) {
  return {s.material.friction, s.material.wall_friction, s.material.restitution};
}

bool fill_material_differs(const Scene& s) { return s.fill.friction_set() || s.fill.restitution_set(); }

void use_material(Simulator& sim, const ContactMaterial& m) {
  sim.set_contact_material(m.friction, m.wall_friction, m.restitution);
}

}  // namespace hopper
