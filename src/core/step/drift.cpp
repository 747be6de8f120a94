// Stage: drift. x += v dt; orientations rotate freely over dt (integrate/integrator.h: the
// closed form for isotropic bodies and in 2D, the symplectic splitting otherwise). Advances
// the clock by one step.
#include "core/bodies.h"
#include "core/step/stages.h"
#include "integrate/integrator.h"

namespace facet {

void drift(const Model& model, State& state) {
  const double dt = model.options.dt;
  const bool two_d = model.options.two_d;
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    if (!moves(model, state, i)) continue;
    if (two_d) {
      state.v[i].y() = 0;
      state.L[i].x() = state.L[i].z() = 0;
    }
    state.x[i] += state.v[i] * dt;
    if (two_d || b.isotropic)
      RigidDrift::isotropicRotation(state.q[i], state.w[i], dt);
    else
      RigidDrift::freeRotation(state.q[i], state.L[i], b.inertia, dt);
  }
  state.time += dt;
  ++state.step;
}

}  // namespace facet
