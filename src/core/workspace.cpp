#include "core/workspace.h"

#include "collision/collision_world.h"
#include "core/model.h"
#include "core/state.h"
#include "core/threads.h"

namespace facet {
namespace {

constexpr int64_t kForever = INT64_MAX;

std::vector<CollisionBody> collisionBodies(const Model& model) {
  std::vector<CollisionBody> out;
  for (const Body& b : model.bodies)
    out.push_back({b.shape,
                   b.mobility == Mobility::Dynamic  ? CollisionBody::Dynamic
                   : b.mobility == Mobility::Static ? CollisionBody::Static
                                                    : CollisionBody::Kinematic,
                   b.x0, b.q0});
  return out;
}

}  // namespace

Workspace::Workspace(const Model& model)
    : collision(std::make_unique<CollisionWorld>(
          model.shapes, collisionBodies(model), model.cohesionReach(),
          model.options.broadphase_margin, model.options.broadphase_skin)) {
  const size_t n = model.bodies.size();
  posed_cache.resize(n);
  posed_stamp.assign(n, -1);
  contact_force.assign(n, Vec3::Zero());
  contact_torque.assign(n, Vec3::Zero());
  v_pred.assign(n, Vec3::Zero());
  w_pred.assign(n, Vec3::Zero());
  threads = resolveThreads(model.options.threads);
  skip_separated = model.options.manifold != ManifoldMethod::Exhaustive;
  travel.assign(n, 0.0);
  travel_x.resize(n);
  travel_q.resize(n);
  for (size_t i = 0; i < n; ++i) travel_x[i] = model.bodies[i].x0, travel_q[i] = model.bodies[i].q0;
}

Workspace::~Workspace() = default;

const PosedPolyhedron& Workspace::posed(const Model& model, const State& state, int i) {
  if (posed_stamp[i] != collide_count && posed_stamp[i] != kForever) {
    const Body& b = model.bodies[i];
    const Shape& s = model.shapes[b.shape];
    posePolyhedron(s.core, s.sweep_radius, state.q[i], state.x[i], posed_cache[i]);
    posed_cache[i].thin = s.thin;
    posed_stamp[i] = b.mobility == Mobility::Static ? kForever : collide_count;
  }
  return posed_cache[i];
}

}  // namespace facet
