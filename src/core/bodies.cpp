#include "core/bodies.h"

#include <sstream>

#include "integrate/integrator.h"

namespace facet {

void blowUp(const State& state, const std::string& what) {
  std::ostringstream s;
  s << "blow-up at t = " << state.time << " s (step " << state.step << "): " << what;
  throw BlowUpError(s.str());
}

Vec3 angularVelocity(const Model& model, const State& state, size_t i, const Vec3& L) {
  const Body& b = model.bodies[i];
  if (model.options.two_d) return Vec3(0, L.y() / state.inertia_y[i], 0);
  if (b.isotropic) return L / b.inertia.x();
  return RigidDrift::angularVelocity(state.q[i], L, b.inertia);
}

double inertiaAboutY(const Body& body, const Quat& q) {
  const Mat3 R = q.toRotationMatrix();
  return (R * body.inertia.asDiagonal() * R.transpose())(1, 1);
}

double kineticEnergy(const Model& model, const State& state, size_t i) {
  return 0.5 * model.bodies[i].mass * state.v[i].squaredNorm() + 0.5 * state.L[i].dot(state.w[i]);
}

double kineticEnergy(const Model& model, const State& state) {
  double e = 0;
  for (size_t i = 0; i < model.bodies.size(); ++i)
    if (moves(model, state, i)) e += kineticEnergy(model, state, i);
  return e;
}

double potentialEnergy(const Model& model, const State& state) {
  double e = 0;
  for (size_t i = 0; i < model.bodies.size(); ++i)
    if (moves(model, state, i)) e -= model.bodies[i].mass * model.options.gravity.dot(state.x[i]);
  return e;
}

double bodyEnergy(const Model& model, const State& state, size_t i) {
  const Body& b = model.bodies[i];
  if (b.mobility != Mobility::Dynamic) return 0;
  return kineticEnergy(model, state, i) - b.mass * model.options.gravity.dot(state.x[i]);
}

State initialState(const Model& model) {
  const size_t n = model.bodies.size();
  State s;
  s.x.resize(n);
  s.q.resize(n);
  s.v.assign(n, Vec3::Zero());
  s.L.assign(n, Vec3::Zero());
  s.w.assign(n, Vec3::Zero());
  s.f.assign(n, Vec3::Zero());
  s.tau.assign(n, Vec3::Zero());
  s.active.assign(n, 1);
  s.inertia_y.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    s.x[i] = b.x0;
    s.q[i] = b.q0;
    s.inertia_y[i] = inertiaAboutY(b, b.q0);
  }
  return s;
}

}  // namespace facet
