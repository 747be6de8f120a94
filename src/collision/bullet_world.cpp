#include "collision/bullet_world.h"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>

#include "core/model.h"
#include "core/state.h"

static_assert(sizeof(btScalar) == 8,
              "facet must link the double-precision Bullet (bullet-float64)");

namespace facet {
namespace {

inline btVector3 toBt(const Vec3& v) {
  return btVector3(v.x(), v.y(), v.z());
}
inline Vec3 fromBt(const btVector3& v) {
  return Vec3(v.x(), v.y(), v.z());
}
inline btTransform toBt(const Vec3& x, const Quat& q) {
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), toBt(x));
}

}  // namespace

struct CollisionWorld::Impl {
  const Model& model;
  double extra;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;  // per model shape (null for planes)
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<int> objectOf;  // body -> index in objects, -1 for planes
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;

  explicit Impl(const Model& m, double ex) : model(m), extra(ex) {}
};

CollisionWorld::CollisionWorld(const Model& model, double extra) : impl_(new Impl(model, extra)) {
  // Bullet's defaults are sized for metre-scale games (0.05 m tree fattening, 0.02 m
  // contact threshold); for centimetre particles they make every pair a candidate.
  gDbvtMargin = model.options.broadphase_margin;
  gContactBreakingThreshold = 0;
  Impl& I = *impl_;
  for (const Shape& s : model.shapes) {
    if (s.type == ShapeType::Sphere) {
      I.shapes.emplace_back(new btSphereShape(s.radius));
    } else if (s.type == ShapeType::Polyhedron) {
      auto* hull = new btConvexHullShape();
      hull->setMargin(s.radius);  // the rounding radius is Bullet's margin; set before points
      for (const Vec3& v : s.core.verts()) hull->addPoint(toBt(v), false);
      hull->recalcLocalAabb();
      I.shapes.emplace_back(hull);
    } else {
      I.shapes.emplace_back(nullptr);
    }
  }
  I.objectOf.assign(model.bodies.size(), -1);
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    btCollisionShape* shape = I.shapes[body.shape].get();
    if (!shape) continue;
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape);
    obj->setUserIndex(static_cast<int>(b));
    obj->setWorldTransform(toBt(body.x0, body.q0));
    const bool wall = body.kind != BodyKind::Dynamic;
    if (wall)
      obj->setCollisionFlags(body.kind == BodyKind::Static
                                 ? btCollisionObject::CF_STATIC_OBJECT
                                 : btCollisionObject::CF_KINEMATIC_OBJECT);
    const int group = wall ? btBroadphaseProxy::StaticFilter : btBroadphaseProxy::DefaultFilter;
    const int mask = wall ? btBroadphaseProxy::DefaultFilter : btBroadphaseProxy::AllFilter;
    I.world.addCollisionObject(obj.get(), group, mask);
    I.objectOf[b] = static_cast<int>(I.objects.size());
    I.objects.push_back(std::move(obj));
  }
}

CollisionWorld::~CollisionWorld() {
  for (auto& o : impl_->objects) impl_->world.removeCollisionObject(o.get());
}

void CollisionWorld::candidatePairs(const State& state, std::vector<std::pair<int, int>>& out) {
  Impl& I = *impl_;
  const auto& bodies = I.model.bodies;
  for (size_t b = 0; b < bodies.size(); ++b) {
    const int oi = I.objectOf[b];
    if (oi < 0) continue;
    btCollisionObject* obj = I.objects[oi].get();
    if (bodies[b].kind == BodyKind::Static && state.step > 0) continue;
    obj->setWorldTransform(toBt(state.x[b], state.q[b]));
    // AABB of the bounding sphere (the same test as the exact layer's prefilter).
    const Shape& s = I.model.shapes[bodies[b].shape];
    btVector3 lo, hi;
    if (bodies[b].kind == BodyKind::Dynamic) {
      const double r = s.bounding_radius + 0.5 * I.extra;
      lo = toBt(state.x[b]) - btVector3(r, r, r);
      hi = toBt(state.x[b]) + btVector3(r, r, r);
    } else {
      obj->getCollisionShape()->getAabb(obj->getWorldTransform(), lo, hi);
      const double r = 0.5 * I.extra;
      lo -= btVector3(r, r, r);
      hi += btVector3(r, r, r);
    }
    I.broadphase.setAabb(obj->getBroadphaseHandle(), lo, hi, &I.dispatcher);
  }
  I.broadphase.calculateOverlappingPairs(&I.dispatcher);
  btOverlappingPairCache* cache = I.broadphase.getOverlappingPairCache();
  const int n = cache->getNumOverlappingPairs();
  btBroadphasePair* pairs = cache->getOverlappingPairArrayPtr();
  out.clear();
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    const int a =
        static_cast<btCollisionObject*>(pairs[i].m_pProxy0->m_clientObject)->getUserIndex();
    const int b =
        static_cast<btCollisionObject*>(pairs[i].m_pProxy1->m_clientObject)->getUserIndex();
    out.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(out.begin(), out.end());
}

bool CollisionWorld::gjkDirection(int a, int b, const State& state, Vec3& n_ab,
                                  double& core_distance) {
  Impl& I = *impl_;
  const auto* sa = static_cast<const btConvexShape*>(I.shapes[I.model.bodies[a].shape].get());
  const auto* sb = static_cast<const btConvexShape*>(I.shapes[I.model.bodies[b].shape].get());
  if (!sa || !sb) return false;
  btGjkPairDetector gjk(sa, sb, &I.simplex, &I.epa);
  btGjkPairDetector::ClosestPointInput in;
  in.m_transformA = toBt(state.x[a], state.q[a]);
  in.m_transformB = toBt(state.x[b], state.q[b]);
  btPointCollector result;
  gjk.getClosestPoints(in, result, nullptr);
  if (!result.m_hasResult) return false;
  const Vec3 nb = fromBt(result.m_normalOnBInWorld);  // on B, pointing towards A
  if (!(nb.squaredNorm() > 0.5)) return false;
  n_ab = -nb.normalized();
  core_distance = result.m_distance + sa->getMargin() + sb->getMargin();
  return std::isfinite(core_distance);
}

int CollisionWorld::objectCount() const {
  return static_cast<int>(impl_->objects.size());
}
int CollisionWorld::scalarBytes() {
  return static_cast<int>(sizeof(btScalar));
}

}  // namespace facet
