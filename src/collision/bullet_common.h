// What the two files that include Bullet share (the collision world, and the dynamics
// baseline in bench/): Eigen <-> Bullet conversions and scoped tuning. Include only from a
// .cpp, so that no bt* type leaves it.
#pragma once
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <LinearMath/btTransform.h>

#include "geometry/types.h"

namespace facet {

inline btVector3 toBt(const Vec3& v) {
  return btVector3(v.x(), v.y(), v.z());
}
inline Vec3 fromBt(const btVector3& v) {
  return Vec3(v.x(), v.y(), v.z());
}
inline btTransform toBt(const Vec3& x, const Quat& q) {
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), toBt(x));
}
inline Quat fromBt(const btQuaternion& q) {
  return Quat(q.w(), q.x(), q.y(), q.z());
}

// Bullet's tuning lives in process-wide globals (the AABB tree's fattening gDbvtMargin and
// the contact threshold gContactBreakingThreshold, in m). Each Bullet user sets its own
// values for the length of a call and puts the previous ones back, so that constructing or
// stepping one never retunes another.
class ScopedBulletTuning {
 public:
  ScopedBulletTuning(double dbvt_margin, double contact_threshold)
      : margin_(gDbvtMargin), threshold_(gContactBreakingThreshold) {
    gDbvtMargin = dbvt_margin;
    gContactBreakingThreshold = contact_threshold;
  }
  ~ScopedBulletTuning() {
    gDbvtMargin = margin_;
    gContactBreakingThreshold = threshold_;
  }
  ScopedBulletTuning(const ScopedBulletTuning&) = delete;
  ScopedBulletTuning& operator=(const ScopedBulletTuning&) = delete;

 private:
  btScalar margin_, threshold_;
};

}  // namespace facet
