// The only part of facet's step that sees Bullet. It owns a btCollisionWorld (dispatcher and
// dynamic-AABB-tree broadphase) and double-precision convex-hull shapes, and hands out plain
// data: candidate body pairs and GJK contact directions. No bt* type leaves this file pair;
// it sees shapes (geometry/) and poses, not the simulator's model or state.
#pragma once
#include <memory>
#include <utility>
#include <vector>

#include "geometry/shape.h"

namespace facet {

// A body as collision detection sees it: its shape, whether it moves, its starting pose.
struct CollisionBody {
  int shape = 0;  // index into the shapes
  enum Motion { Dynamic, Static, Kinematic } motion = Dynamic;
  Vec3 x0 = Vec3::Zero();  // (m)
  Quat q0 = Quat::Identity();
};

class CollisionWorld {
 public:
  // Every body except planes gets a collision object; walls never pair with walls. `reach`
  // (m) widens each AABB (the cohesion distance); `broadphase_margin` (m) is the AABB tree's
  // fattening (Bullet's gDbvtMargin, set for this world's calls only). `skin` (m) > 0 keeps
  // a Verlet list: the AABBs are widened by skin / 2 more, and the pairs found last hold
  // (Bullet is not asked again) while no dynamic body has moved skin / 2 from where it was
  // then and no kinematic one has moved at all: every pair that could be within reach is
  // among them.
  CollisionWorld(const std::vector<Shape>& shapes, const std::vector<CollisionBody>& bodies,
                 double reach, double broadphase_margin, double skin = 0);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // Moves the objects of dynamic and kinematic bodies (and static ones when `move_static`)
  // to the poses x (m), q and runs the broadphase: `out` receives the candidate pairs (a < b
  // by body index), sorted, and it returns true. With a skin, unless `rebuild`, it returns
  // false and leaves `out` alone (the caller's pairs from the last run) while they still hold.
  bool candidatePairs(const std::vector<Vec3>& x, const std::vector<Quat>& q, bool move_static,
                      std::vector<std::pair<int, int>>& out, bool rebuild = false);

  // Bullet's GJK between the cores of polyhedral bodies a and b at poses (xa, qa), (xb, qb):
  // contact direction from a towards b (unit) and the distance between the cores (m). Returns
  // false if GJK gave no usable answer. The direction only guides the exact manifold (see
  // exact_manifold.h).
  bool gjkDirection(int a, int b, const Vec3& xa, const Quat& qa, const Vec3& xb, const Quat& qb,
                    Vec3& n_ab, double& core_distance);

  // Bodies in the world and the size of Bullet's btScalar (8 for the float64 build).
  int objectCount() const;
  long broadphaseRuns() const;  // how many times candidatePairs asked Bullet
  static int scalarBytes();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facet
