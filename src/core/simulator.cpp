#include "core/simulator.h"

#include <chrono>

#include "collision/collision_world.h"
#include "core/step/stages.h"
#include "core/workspace.h"

namespace facet {

Simulator::Simulator(const Model& model) : model_(model) {
  if (!model.finalized()) throw ModelError("Simulator: the model must be finalized first");
  state_ = initialState(model);
  ws_ = std::make_unique<Workspace>(model);
}

Simulator::~Simulator() = default;

Simulator::ThreadUse Simulator::threadUse() const {
  const ThreadTuner& t = ws_->tuner;
  if (!t.active()) return {ws_->threads, 0, 0};
  return {t.max(), t.stepsOnOne(), t.stepsOnAll()};
}

// One step of kick-drift-kick (integrate/integrator.h), as its stages; with the thread tuner,
// timed for it.
void Simulator::step() {
  if (!state_.forces_current) computeForces();
  ThreadTuner& tuner = ws_->tuner;
  std::chrono::steady_clock::time_point start;
  if (tuner.active()) {
    ws_->useThreads(tuner.threads());
    start = std::chrono::steady_clock::now();
  }
  Profile* p = timer();
  {
    StageTimer t(p, Stage::Guards);
    checkStepLength(model_, state_);  // a step that could jump a wall is refused
  }
  {
    StageTimer t(p, Stage::Kick);
    halfKick(model_, state_);  // v(t + dt/2), L(t + dt/2) from the forces at t
  }
  {
    StageTimer t(p, Stage::Drift);
    drift(model_, state_);  // x(t + dt), q(t + dt); the clock advances
  }
  {
    StageTimer t(p, Stage::WallMotion);
    moveWalls(model_, state_);  // walls at t + dt
  }
  forces();  // at t + dt: collide, contact forces, gravity
  {
    StageTimer t(p, Stage::Kick);
    halfKick(model_, state_);  // v(t + dt), L(t + dt)
  }
  {
    StageTimer t(p, Stage::Guards);
    checkGuards(model_, state_, *ws_);  // finite values, energy budget
  }
  ++profile_.steps;
  if (tuner.active() && ws_->threads == 1) ++profile_.steps_on_one_thread;
  if (tuner.active())
    tuner.stepped(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void Simulator::forces() {
  Profile* p = timer();
  collide(model_, state_, *ws_, p);  // broadphase, narrowphase, manifold
  {
    StageTimer t(p, Stage::ContactForces);
    contactForces(model_, state_, *ws_);
  }
  {
    StageTimer t(p, Stage::BodyForces);
    bodyForces(model_, state_);
  }
}

// The laws predict velocities from the forces at the state; a fresh state has none yet.
void Simulator::computeForces() {
  moveWalls(model_, state_);
  for (Vec3& f : state_.f) f.setZero();
  for (Vec3& t : state_.tau) t.setZero();
  forces();
  state_.energy_reference = kineticEnergy() + potentialEnergy();
  state_.forces_current = true;
}

void Simulator::run(double duration) {
  const double t_end = state_.time + duration;
  while (state_.time < t_end - 0.5 * model_.options.dt) step();
}

void Simulator::detect() {
  collide(model_, state_, *ws_, timer());
}

const CollideCounts& Simulator::counts() const {
  return ws_->counts;
}

long Simulator::broadphaseRuns() const {
  return ws_->collision->broadphaseRuns();
}

const std::vector<ContactPair>& Simulator::contactPairs() const {
  return ws_->pairs;
}
const std::vector<ContactPoint>& Simulator::contactPoints() const {
  return ws_->points;
}
const std::vector<double>& Simulator::pairNormalForces() const {
  return ws_->pair_normal_force;
}
const std::vector<double>& Simulator::pairTangentialForces() const {
  return ws_->pair_tangential_force;
}
Vec3 Simulator::contactForce(int i) const {
  return ws_->contact_force[i];
}
Vec3 Simulator::contactTorque(int i) const {
  return ws_->contact_torque[i];
}

void Simulator::setPose(int i, const Vec3& x, const Quat& q) {
  state_.x[i] = x;
  state_.q[i] = q.normalized();
  state_.inertia_y[i] = inertiaAboutY(model_.bodies[i], state_.q[i]);
}

void Simulator::setVelocity(int i, const Vec3& v) {
  state_.v[i] = v;
}

void Simulator::setAngularVelocity(int i, const Vec3& w) {
  const Body& b = model_.bodies[i];
  const Mat3 R = state_.q[i].toRotationMatrix();
  state_.L[i] = R * b.inertia.asDiagonal() * R.transpose() * w;
  state_.w[i] = w;
}

void Simulator::activate(int i, const Vec3& x, const Quat& q, const Vec3& v, const Vec3& w) {
  if (state_.active[i] && model_.bodies[i].mobility == Mobility::Dynamic)
    state_.energy_added -= bodyEnergy(model_, state_, i);
  state_.active[i] = 1;
  setPose(i, x, q);
  state_.v[i] = v;
  setAngularVelocity(i, w);
  state_.f[i].setZero();  // its forces are unknown until the next step's
  state_.tau[i].setZero();
  state_.energy_added += bodyEnergy(model_, state_, i);
}

void Simulator::deactivate(int i) {
  if (!state_.active[i]) return;
  state_.active[i] = 0;
  if (model_.bodies[i].mobility != Mobility::Dynamic) return;
  state_.energy_added -= bodyEnergy(model_, state_, i);
  // Parked 1 m apart, 10 km below: never a broadphase pair with anything.
  state_.x[i] = Vec3(static_cast<double>(i), 0, -1e4);
  state_.v[i].setZero();
  state_.L[i].setZero();
  state_.w[i].setZero();
  state_.f[i].setZero();
  state_.tau[i].setZero();
}

void Simulator::restore(const State& s) {
  const size_t n = model_.bodies.size();
  for (size_t m : {s.x.size(), s.q.size(), s.v.size(), s.L.size(), s.w.size(), s.f.size(),
                   s.tau.size(), s.inertia_y.size(), s.active.size()})
    if (m != n)
      throw ModelError("restore: the state has arrays of " + std::to_string(m) +
                       " bodies, the model " + std::to_string(n));
  state_ = s;
}

}  // namespace facet
