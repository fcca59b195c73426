// The contact material of the fill (physics.md §5, [fill] friction and restitution): the
// pour and the settle may use other sliding friction and restitution than the flow (a
// frictionless deposition packs denser). The run loop (run/run_loop.cpp) switches the engine
// to the fill's values when the pour starts and back to the scene's [material] when the
// outlet opens, for a fill just made and for a pile loaded from a file alike; checkpoints
// are taken after the outlet opened only, so a resumed run has the scene's values.
#pragma once
#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace hopper {

struct ContactMaterial {
  double friction, wall_friction, restitution;
};
ContactMaterial fill_material(const Scene& s);   // [fill] where set, else [material]
ContactMaterial scene_material(const Scene& s);  // [material]
bool fill_material_differs(const Scene& s);       // a [fill] key set

void use_material(Simulator& sim, const ContactMaterial& m);

}  // namespace hopper
