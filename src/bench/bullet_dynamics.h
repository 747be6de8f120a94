// The baseline a newcomer would try first: Bullet's own rigid-body dynamics (its sequential
// impulse solver, restitution and friction per body, a fixed game-like or small step) on the
// same model, for comparison with facet's DEM. Not facet's response: it lives with the
// benchmarks, outside the core library. Bullet types stay in the .cpp.
#pragma once
#include <memory>

#include "core/model.h"
#include "core/state.h"

namespace facet {

class BulletDynamics {
 public:
  // The model's particles start at `start` (positions, orientations, velocities); walls are
  // its static planes and polyhedra. Restitution, friction and rolling friction come from
  // the materials (Bullet multiplies the two bodies' values; walls get 1 so that the
  // particle's value is the pair's). Bullet's default thresholds, as a newcomer has them.
  BulletDynamics(const Model& model, const State& start);
  ~BulletDynamics();
  // Advances by dt (s) in one fixed step of Bullet's solver.
  void step(double dt);
  // Takes a body out of the world (an opened gate, a discharged particle).
  void remove(int body);
  // The particles' poses, velocities and angular momenta now (walls untouched).
  void read(State& out) const;
  double time() const { return time_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double time_ = 0;
};

}  // namespace facet
