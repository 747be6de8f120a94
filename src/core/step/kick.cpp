// Stage: half kick. v += f/m dt/2 and L += tau dt/2 for every moving body (in 2D only the
// x-z force and the y torque act), then the angular velocity from the new L.
#include "core/bodies.h"
#include "core/step/stages.h"

namespace facet {

void halfKick(const Model& model, State& state) {
  const double h = 0.5 * model.options.dt;
  const bool two_d = model.options.two_d;
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    if (!moves(model, state, i)) continue;
    Vec3 f = state.f[i];
    Vec3 tau = state.tau[i];
    if (two_d) {
      f.y() = 0;
      tau.x() = tau.z() = 0;
    }
    state.v[i] += f * (h / model.bodies[i].mass);
    state.L[i] += tau * h;
    state.w[i] = angularVelocity(model, state, i, state.L[i]);
  }
}

}  // namespace facet
