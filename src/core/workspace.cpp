#include "core/workspace.h"

#include <algorithm>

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

// The Verlet list's skin (m): the option's, or if it is negative (auto) a tenth of the
// smallest particle's bounding radius.
double skinOf(const Model& model) {
  if (model.options.broadphase_skin >= 0) return model.options.broadphase_skin;
  double r = 0;
  for (const Body& b : model.bodies)
    if (b.mobility == Mobility::Dynamic) {
      const double rb = model.shapes[b.shape].bounding_radius;
      r = r > 0 ? std::min(r, rb) : rb;
    }
  return 0.1 * r;
}

}  // namespace

Workspace::Workspace(const Model& model)
    : skin(skinOf(model)),
      collision(std::make_unique<CollisionWorld>(model.shapes, collisionBodies(model),
                                                 model.cohesionReach(),
                                                 model.options.broadphase_margin, skin)) {
  const size_t n = model.bodies.size();
  posed_cache.resize(n);
  posed_stamp.assign(n, -1);
  contact_force.assign(n, Vec3::Zero());
  contact_torque.assign(n, Vec3::Zero());
  v_pred.assign(n, Vec3::Zero());
  w_pred.assign(n, Vec3::Zero());
  threads = resolveThreads(model.options.threads);
  bool polyhedra = false;  // particles with poses and plate contacts worth a parallel loop
  for (const Body& b : model.bodies)
    polyhedra = polyhedra || (b.mobility == Mobility::Dynamic &&
                              model.shapes[b.shape].type == ShapeType::Polyhedron);
  pose_parallel = polyhedra;
  useThreads(threads);
  // Probes of 200 steps in cycles of 5000: a choice that is 30 % slower costs 1 % in probing.
  if (model.options.thread_tuning && threads > 1) tuner = ThreadTuner(threads, 200, 5000);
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
