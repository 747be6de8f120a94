#include "bench/bullet_dynamics.h"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/ConstraintSolver/btSequentialImpulseConstraintSolver.h>
#include <BulletDynamics/Dynamics/btDiscreteDynamicsWorld.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <LinearMath/btDefaultMotionState.h>

#include <vector>

#include "collision/bullet_common.h"

namespace facet {
namespace {

// Bullet's own defaults, as a newcomer gets them, for this baseline's calls.
struct NewcomerTuning : ScopedBulletTuning {
  NewcomerTuning() : ScopedBulletTuning(0.05, 0.02) {}
};

}  // namespace

struct BulletDynamics::Impl {
  const Model& model;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motions;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // per model body (null if none)
  explicit Impl(const Model& m) : model(m) {}
  ~Impl() {
    for (auto& b : bodies)
      if (b) world.removeRigidBody(b.get());
  }
};

BulletDynamics::BulletDynamics(const Model& model, const State& start) : impl_(new Impl(model)) {
  const NewcomerTuning tuning;
  Impl& I = *impl_;
  I.world.setGravity(toBt(model.options.gravity));
  I.bodies.resize(model.bodies.size());
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    if (i < start.active.size() && !start.active[i]) continue;
    const Shape& s = model.shapes[b.shape];
    std::unique_ptr<btCollisionShape> shape;
    Vec3 x = start.x[i];
    Quat q = start.q[i];
    if (isRound(s.type)) {
      shape = std::make_unique<btSphereShape>(s.sweep_radius);
    } else if (s.type == ShapeType::Plane) {
      const Vec3 n = q * Vec3::UnitZ();
      shape = std::make_unique<btStaticPlaneShape>(toBt(n), n.dot(x));
      x = Vec3::Zero();
      q = Quat::Identity();
    } else {
      // The rounded polyhedron as Bullet models it: the core's hull with margin = rounding.
      auto hull = std::make_unique<btConvexHullShape>();
      hull->setMargin(s.sweep_radius > 0 ? s.sweep_radius : 1e-4);
      for (const Vec3& v : s.core.verts()) hull->addPoint(toBt(v), false);
      hull->recalcLocalAabb();
      shape = std::move(hull);
    }
    const bool dynamic = b.mobility == Mobility::Dynamic;
    const btScalar mass = dynamic ? b.mass : 0;
    const btVector3 inertia = dynamic ? toBt(b.inertia) : btVector3(0, 0, 0);
    const btTransform t = toBt(x, q);
    auto motion = std::make_unique<btDefaultMotionState>(t);
    btRigidBody::btRigidBodyConstructionInfo info(mass, motion.get(), shape.get(), inertia);
    const Material& mat = model.materials[b.material];
    info.m_restitution = dynamic ? mat.restitution : 1.0;
    info.m_friction = dynamic ? mat.friction : 1.0;
    info.m_rollingFriction = dynamic ? mat.rolling : 1.0;
    auto body = std::make_unique<btRigidBody>(info);
    if (dynamic) {
      body->setLinearVelocity(toBt(start.v[i]));
      if (i < start.w.size()) body->setAngularVelocity(toBt(start.w[i]));
      body->setActivationState(DISABLE_DEACTIVATION);
    }
    I.world.addRigidBody(body.get());
    I.shapes.push_back(std::move(shape));
    I.motions.push_back(std::move(motion));
    I.bodies[i] = std::move(body);
  }
}

BulletDynamics::~BulletDynamics() = default;

void BulletDynamics::step(double dt) {
  const NewcomerTuning tuning;
  impl_->world.stepSimulation(dt, 0);  // one fixed step of dt, no substepping
  time_ += dt;
}

void BulletDynamics::remove(int body) {
  auto& b = impl_->bodies[static_cast<size_t>(body)];
  if (!b) return;
  impl_->world.removeRigidBody(b.get());
  b.reset();
}

void BulletDynamics::read(State& out) const {
  const Model& m = impl_->model;
  out.time = time_;
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    const btRigidBody* b = impl_->bodies[i].get();
    if (!b || m.bodies[i].mobility != Mobility::Dynamic) continue;
    const btTransform& t = b->getCenterOfMassTransform();
    out.x[i] = fromBt(t.getOrigin());
    out.q[i] = fromBt(t.getRotation());
    out.v[i] = fromBt(b->getLinearVelocity());
    out.w[i] = fromBt(b->getAngularVelocity());
    const Mat3 R = out.q[i].toRotationMatrix();
    out.L[i] = R * m.bodies[i].inertia.asDiagonal() * R.transpose() * out.w[i];
  }
}

}  // namespace facet
