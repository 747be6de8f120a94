#include "collision/collision_world.h"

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

#include "collision/bullet_common.h"

static_assert(sizeof(btScalar) == 8,
              "facet must link the double-precision Bullet (bullet-float64)");

namespace facet {
namespace {

// Bullet's defaults are sized for metre-scale games (0.05 m tree fattening, 0.02 m contact
// threshold); for centimetre particles they make every pair a candidate. This world's calls
// use the scene's broadphase margin and no threshold.
struct ScopedTuning : ScopedBulletTuning {
  explicit ScopedTuning(double dbvt_margin) : ScopedBulletTuning(dbvt_margin, 0) {}
};

}  // namespace

struct CollisionWorld::Impl {
  std::vector<CollisionBody> bodies;
  std::vector<double> bounding_radius;  // per shape (m)
  double reach, dbvt_margin;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;  // per model shape (null for planes)
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<int> objectOf;                   // body -> index in objects, -1 for planes
  std::vector<std::pair<int, int>> unsorted;   // candidatePairs' scratch
  std::vector<int> bucket_start, bucket_fill;  // per body a: where its pairs go
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;

  // The Verlet list (skin > 0): the poses when Bullet last ran, and the pairs it gave.
  double skin = 0;
  bool built = false;
  long runs = 0;
  std::vector<Vec3> built_x;
  std::vector<Quat> built_q;

  Impl(const std::vector<CollisionBody>& b, double r, double margin, double s)
      : bodies(b), reach(r), dbvt_margin(margin), skin(s) {}

  // Whether the pairs of the last run still hold every pair within reach at (x, q).
  bool listHolds(const std::vector<Vec3>& x, const std::vector<Quat>& q) const {
    if (!built) return false;
    const double limit = 0.25 * skin * skin;
    for (size_t b = 0; b < bodies.size(); ++b) {
      if (objectOf[b] < 0 || bodies[b].motion == CollisionBody::Static) continue;
      if (bodies[b].motion == CollisionBody::Dynamic) {
        if ((x[b] - built_x[b]).squaredNorm() > limit) return false;
      } else if (x[b] != built_x[b] || q[b].coeffs() != built_q[b].coeffs()) {
        return false;
      }
    }
    return true;
  }
};

CollisionWorld::CollisionWorld(const std::vector<Shape>& shapes,
                               const std::vector<CollisionBody>& bodies, double reach,
                               double broadphase_margin, double skin)
    : impl_(new Impl(bodies, reach, broadphase_margin, skin)) {
  const ScopedTuning tuning(broadphase_margin);
  Impl& I = *impl_;
  for (const Shape& s : shapes) {
    I.bounding_radius.push_back(s.bounding_radius);
    if (isRound(s.type)) {
      I.shapes.emplace_back(new btSphereShape(s.sweep_radius));
    } else if (s.type == ShapeType::Polyhedron) {
      auto* hull = new btConvexHullShape();
      hull->setMargin(s.sweep_radius);  // the rounding radius is Bullet's margin; set before points
      for (const Vec3& v : s.core.verts()) hull->addPoint(toBt(v), false);
      hull->recalcLocalAabb();
      I.shapes.emplace_back(hull);
    } else {
      I.shapes.emplace_back(nullptr);
    }
  }
  I.objectOf.assign(bodies.size(), -1);
  for (size_t b = 0; b < bodies.size(); ++b) {
    const CollisionBody& body = bodies[b];
    btCollisionShape* shape = I.shapes[body.shape].get();
    if (!shape) continue;
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape);
    obj->setUserIndex(static_cast<int>(b));
    const bool wall = body.motion != CollisionBody::Dynamic;
    // Bullet's tree pairs each new proxy with every one it overlaps at once: particles all
    // inserted at one point (their x0 before they are poured) made n^2 / 2 pairs, 860 MB for
    // 3100 discs. They enter 1 m apart, far below; candidatePairs moves them to their state.
    obj->setWorldTransform(toBt(wall ? body.x0 : Vec3(static_cast<double>(b), 0, -1e4), body.q0));
    if (wall)
      obj->setCollisionFlags(body.motion == CollisionBody::Static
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
  // Removing an object makes Bullet walk every overlapping pair for the object's own
  // (objects x pairs: 0.8 s for the 1780 spheres of the conical hopper): the pairs go first,
  // each found by its hash, the objects after, last first.
  btOverlappingPairCache* cache = impl_->broadphase.getOverlappingPairCache();
  btBroadphasePairArray& pairs = cache->getOverlappingPairArray();
  while (pairs.size() > 0) {
    const btBroadphasePair& p = pairs[pairs.size() - 1];
    cache->removeOverlappingPair(p.m_pProxy0, p.m_pProxy1, &impl_->dispatcher);
  }
  for (auto o = impl_->objects.rbegin(); o != impl_->objects.rend(); ++o)
    impl_->world.removeCollisionObject(o->get());
}

bool CollisionWorld::candidatePairs(const std::vector<Vec3>& x, const std::vector<Quat>& q,
                                    bool move_static, std::vector<std::pair<int, int>>& out,
                                    bool rebuild) {
  Impl& I = *impl_;
  if (I.skin > 0 && !move_static && !rebuild && I.listHolds(x, q)) return false;
  ++I.runs;
  const ScopedTuning tuning(I.dbvt_margin);
  const auto& bodies = I.bodies;
  const double pad = 0.5 * (I.reach + I.skin);  // each AABB's widening (m)
  for (size_t b = 0; b < bodies.size(); ++b) {
    const int oi = I.objectOf[b];
    if (oi < 0) continue;
    btCollisionObject* obj = I.objects[oi].get();
    if (bodies[b].motion == CollisionBody::Static && !move_static) continue;
    obj->setWorldTransform(toBt(x[b], q[b]));
    // AABB of the bounding sphere (the same test as the exact layer's prefilter).
    btVector3 lo, hi;
    if (bodies[b].motion == CollisionBody::Dynamic) {
      const double r = I.bounding_radius[bodies[b].shape] + pad;
      lo = toBt(x[b]) - btVector3(r, r, r);
      hi = toBt(x[b]) + btVector3(r, r, r);
    } else {
      obj->getCollisionShape()->getAabb(obj->getWorldTransform(), lo, hi);
      lo -= btVector3(pad, pad, pad);
      hi += btVector3(pad, pad, pad);
    }
    I.broadphase.setAabb(obj->getBroadphaseHandle(), lo, hi, &I.dispatcher);
  }
  I.broadphase.calculateOverlappingPairs(&I.dispatcher);
  btOverlappingPairCache* cache = I.broadphase.getOverlappingPairCache();
  const int n = cache->getNumOverlappingPairs();
  btBroadphasePair* pairs = cache->getOverlappingPairArrayPtr();
  // Sorted by (a, b): a counting sort by a (bodies are few), then each a's short run by b.
  // The same order as std::sort, in linear time (the sort was 2 % of a dense dice step).
  std::vector<int>& start = I.bucket_start;
  start.assign(bodies.size() + 1, 0);
  I.unsorted.resize(n);
  for (int i = 0; i < n; ++i) {
    const int a =
        static_cast<btCollisionObject*>(pairs[i].m_pProxy0->m_clientObject)->getUserIndex();
    const int b =
        static_cast<btCollisionObject*>(pairs[i].m_pProxy1->m_clientObject)->getUserIndex();
    I.unsorted[i] = {std::min(a, b), std::max(a, b)};
    ++start[I.unsorted[i].first + 1];
  }
  for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  out.resize(n);
  I.bucket_fill.assign(start.begin(), start.end() - 1);
  for (const auto& p : I.unsorted) out[I.bucket_fill[p.first]++] = p;
  for (size_t k = 0; k + 1 < start.size(); ++k)
    std::sort(out.begin() + start[k], out.begin() + start[k + 1]);
  if (I.skin > 0) {
    I.built_x = x;
    I.built_q = q;
    I.built = true;
  }
  return true;
}

long CollisionWorld::broadphaseRuns() const {
  return impl_->runs;
}

bool CollisionWorld::gjkDirection(int a, int b, const Vec3& xa, const Quat& qa, const Vec3& xb,
                                  const Quat& qb, Vec3& n_ab, double& core_distance) {
  Impl& I = *impl_;
  const ScopedTuning tuning(I.dbvt_margin);
  const auto* sa = static_cast<const btConvexShape*>(I.shapes[I.bodies[a].shape].get());
  const auto* sb = static_cast<const btConvexShape*>(I.shapes[I.bodies[b].shape].get());
  if (!sa || !sb) return false;
  btGjkPairDetector gjk(sa, sb, &I.simplex, &I.epa);
  btGjkPairDetector::ClosestPointInput in;
  in.m_transformA = toBt(xa, qa);
  in.m_transformB = toBt(xb, qb);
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
