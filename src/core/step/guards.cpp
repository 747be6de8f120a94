// Stage: guards. Before a step moves anything: no body may travel further than a fraction of
// the smaller of its size and the thinnest wall (it could pass through a wall unseen). After
// it: positions, velocities and spins are finite, and every guard_every steps the mechanical
// energy stays within the energy supplied (the reference, the walls' work, inserted
// particles, what cohesion can release) plus a slack.
#include <cmath>
#include <sstream>

#include "core/bodies.h"
#include "core/step/stages.h"
#include "core/workspace.h"

namespace facet {

void checkStepLength(const Model& model, const State& state) {
  const Options& opt = model.options;
  const double wall = model.stability().thinnest_wall;
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    if (!moves(model, state, i)) continue;
    const double size = model.bodySize(static_cast<int>(i));
    const double reach = opt.max_step_fraction * std::min(size, wall > 0 ? wall : 1e300);
    const double step = state.v[i].norm() * opt.dt;
    if (step > reach) {
      std::ostringstream s;
      s << "body " << i << " (" << model.shapes[model.bodies[i].shape].name << ") moves " << step
        << " m in one step at " << state.v[i].norm() << " m/s, more than " << reach
        << " m (max_step_fraction of the smaller of its size and the thinnest wall, "
        << (wall < 1e300 ? wall : size) << " m): it could pass through a wall unseen";
      blowUp(state, s.str());
    }
  }
}

void checkGuards(const Model& model, const State& state, const Workspace& ws) {
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    if (!moves(model, state, i)) continue;
    const bool ok = state.x[i].allFinite() && state.v[i].allFinite() && state.L[i].allFinite() &&
                    state.q[i].coeffs().allFinite();
    if (!ok)
      blowUp(state, "body " + std::to_string(i) + " (" + model.shapes[model.bodies[i].shape].name +
                        ") has a non-finite position, velocity or spin");
  }
  const Options& opt = model.options;
  if (opt.guard_every <= 0 || state.step % opt.guard_every != 0) return;
  const double e = kineticEnergy(model, state) + potentialEnergy(model, state);
  const double e0 = state.energy_reference;
  const double budget = e0 + state.wall_work + state.energy_added;
  // Cohesion is a source: each contact point can release fc dc / 2 + fc^2 / (2 kn).
  const double cohesive = model.cohesionEnergyPerPoint() * static_cast<double>(ws.points.size());
  const double allowed =
      cohesive + opt.energy_guard_slack * (std::abs(e0) + std::abs(state.wall_work) +
                                           state.energy_added + model.energyScale());
  if (!(e - budget > allowed)) return;
  int fast = -1;  // name the fastest body
  double vmax = -1;
  for (size_t i = 0; i < model.bodies.size(); ++i)
    if (moves(model, state, i) && state.v[i].norm() > vmax)
      vmax = state.v[i].norm(), fast = static_cast<int>(i);
  std::ostringstream s;
  s << "mechanical energy " << e << " J exceeds the energy supplied (" << budget << " J) by "
    << e - budget << " J with no source; fastest body " << fast << " at " << vmax
    << " m/s. The time step is too large for the contact stiffness.";
  blowUp(state, s.str());
}

}  // namespace facet
