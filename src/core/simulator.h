// The simulator: a model (read-only), the state it evolves and a workspace of rebuildable
// caches. One step reads as its stages (Simulator::step, core/step/).
#pragma once
#include <memory>
#include <vector>

#include "collision/contact.h"
#include "core/bodies.h"
#include "core/model.h"
#include "core/profile.h"
#include "core/state.h"

namespace facet {

struct Workspace;

class Simulator {
 public:
  // `model` must be finalized and outlive the simulator. Bodies start at their x0, q0 at rest.
  explicit Simulator(const Model& model);
  ~Simulator();

  const Model& model() const { return model_; }
  const State& state() const { return state_; }

  // Edits that keep the state consistent (orientation normalised, inertia about y and
  // angular velocity derived); for placing bodies before or between steps.
  void setPose(int i, const Vec3& x, const Quat& q);
  void setVelocity(int i, const Vec3& v);         // (m/s)
  void setAngularVelocity(int i, const Vec3& w);  // world (rad/s), i.e. its angular momentum
  // Puts body i into the simulation at a pose and velocity (a particle poured in); its energy
  // is added to the energy guard's budget.
  void activate(int i, const Vec3& x, const Quat& q, const Vec3& v = Vec3::Zero(),
                const Vec3& w = Vec3::Zero());
  // Takes body i out (a discharged particle, or an opened gate); a particle is parked far
  // away at rest and its energy leaves the budget.
  void deactivate(int i);
  bool active(int i) const { return state_.active[i] != 0; }
  // Replaces the whole state (a reloaded snapshot): an assignment. With forces_current the
  // run continues as the saved one would; without, the next step computes the forces first.
  // Throws ModelError if the state is not one of this model (body counts).
  void restore(const State& s);

  void step();
  // The thread counts the steps ran on (core/thread_tuner.h): the model's count, and how many
  // steps on one thread and how many on that count (both 0 when the tuner is off: every step
  // on the model's count).
  struct ThreadUse {
    int threads;
    long on_one, on_all;
  };
  ThreadUse threadUse() const;
  void run(double duration);  // steps until state().time advances by `duration` (s)
  // Collision detection only (no forces, no motion), for tests and benchmarks.
  void detect();
  // The forces at the current state, nothing moved (walls posed, collide, contact forces,
  // body forces); the energy guard's reference is taken here. step() calls it first when the
  // state's forces are not current; tests call it to read contactForce() at a pose.
  void computeForces();

  // Contacts found in the last step: pairs index ranges of points.
  const std::vector<ContactPair>& contactPairs() const;
  const std::vector<ContactPoint>& contactPoints() const;
  // Per pair of contactPairs(), in the last step: the normal force summed over its points
  // (net: with damping and cohesion) and the magnitude of its tangential force (N).
  const std::vector<double>& pairNormalForces() const;
  const std::vector<double>& pairTangentialForces() const;
  // Total contact force (N) and torque (N m) on body i in the last step.
  Vec3 contactForce(int i) const;
  Vec3 contactTorque(int i) const;

  // Wall time per stage since the last reset (on by default).
  const Profile& profile() const { return profile_; }
  const CollideCounts& counts() const;  // since the simulator was made
  long broadphaseRuns() const;          // times Bullet's broadphase ran (CollisionWorld)
  void resetProfile() { profile_ = Profile{}; }
  void setProfiling(bool on) { profiling_ = on; }

  double kineticEnergy() const { return facet::kineticEnergy(model_, state_); }      // (J)
  double potentialEnergy() const { return facet::potentialEnergy(model_, state_); }  // (J)

 private:
  void forces();
  Profile* timer() { return profiling_ ? &profile_ : nullptr; }

  const Model& model_;
  State state_;
  std::unique_ptr<Workspace> ws_;
  Profile profile_;
  bool profiling_ = true;
};

}  // namespace facet
