// The only part of facet that sees Bullet. It owns a btCollisionWorld (dispatcher and
// dynamic-AABB-tree broadphase) and double-precision convex-hull shapes, and hands out plain
// data: candidate body pairs and GJK contact directions. No bt* type leaves this file pair.
#pragma once
#include <memory>
#include <utility>
#include <vector>

#include "geometry/types.h"

namespace facet {

class Model;
struct State;

class CollisionWorld {
 public:
  // Every body except planes gets a collision object; walls never pair with walls.
  // `extra` (m) widens each AABB (the cohesion distance).
  CollisionWorld(const Model& model, double extra);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // Moves the objects of dynamic and kinematic bodies to `state` and runs the broadphase.
  // `out` receives the candidate pairs (a < b by body index), sorted.
  void candidatePairs(const State& state, std::vector<std::pair<int, int>>& out);

  // Bullet's GJK between the cores of polyhedral bodies a and b: contact direction from a
  // towards b (unit) and the distance between the cores (m). Returns false if GJK gave no
  // usable answer. The direction only guides the exact manifold (see exact_manifold.h).
  bool gjkDirection(int a, int b, const State& state, Vec3& n_ab, double& core_distance);

  // Bodies in the world and the size of Bullet's btScalar (8 for the float64 build).
  int objectCount() const;
  static int scalarBytes();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facet
