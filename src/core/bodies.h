// Per-body quantities the stages share: which bodies move, angular velocity from angular
// momentum, energies. One definition each.
#pragma once
#include <stdexcept>
#include <string>

#include "core/model.h"
#include "core/state.h"

namespace facet {

// Thrown when the state blows up; the message says which body, when and why.
struct BlowUpError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Throws BlowUpError("blow-up at t = T s (step N): " + what).
[[noreturn]] void blowUp(const State& state, const std::string& what);

// A dynamic body in the simulation: integrated, detected, counted in the energy.
inline bool moves(const Model& model, const State& state, size_t i) {
  return model.bodies[i].mobility == Mobility::Dynamic && state.active[i];
}

// World angular velocity of dynamic body i with angular momentum L (kg m^2/s) at its
// orientation: about y only in 2D, L / I for isotropic bodies, R diag(1/I) R^T L otherwise.
Vec3 angularVelocity(const Model& model, const State& state, size_t i, const Vec3& L);
// Moment of inertia about y at orientation q (kg m^2), for State::inertia_y.
double inertiaAboutY(const Body& body, const Quat& q);

// Kinetic energy 1/2 m v^2 + 1/2 L . w of body i (J).
double kineticEnergy(const Model& model, const State& state, size_t i);
// Over the moving bodies: kinetic, gravitational potential (relative to the origin) (J).
double kineticEnergy(const Model& model, const State& state);
double potentialEnergy(const Model& model, const State& state);
// Kinetic plus potential energy of dynamic body i, active or not (J).
double bodyEnergy(const Model& model, const State& state, size_t i);

// The state a model starts in: every body at its x0, q0, at rest, active, no forces yet.
State initialState(const Model& model);

}  // namespace facet
