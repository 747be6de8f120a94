// Stage: body forces. Gravity on every moving body.
#include "core/bodies.h"
#include "core/step/stages.h"

namespace facet {

void bodyForces(const Model& model, State& state) {
  const Vec3 g = model.options.gravity;
  for (size_t i = 0; i < model.bodies.size(); ++i)
    if (moves(model, state, i)) state.f[i] += model.bodies[i].mass * g;
}

}  // namespace facet
