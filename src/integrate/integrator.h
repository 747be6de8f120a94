// Explicit kick-drift-kick (velocity Verlet / leap-frog) integration of rigid bodies.
//
// Translation: v += F/m dt/2, x += v dt, (forces), v += F/m dt/2.
// Rotation of a non-spherical body keeps the angular momentum L in the world frame; the
// kick is L += tau dt/2, and the torque-free drift is the symplectic splitting of the free
// rigid body of Dullweber, Leimkuhler and McLachlan (J. Chem. Phys. 107, 5840 (1997)):
// exact rotations about the body axes 1, 2, 3, 2, 1 for dt/2, dt/2, dt, dt/2, dt/2. Each
// sub-rotation preserves L exactly, so a torque-free body conserves its angular momentum
// vector to round-off and its kinetic energy without drift (bounded O(dt^2) error).
// Spheres (isotropic inertia) rotate in closed form about w = L / I.
// 2D mode: motion in the x-z plane and rotation about y only.
#pragma once
#include "geometry/types.h"

namespace facet {

struct RigidDrift {
  // Rotates orientation q (body -> world) by the free motion of a body with principal
  // moments I (kg m^2) and world angular momentum L over time h (s).
  static void freeRotation(Quat& q, const Vec3& L, const Vec3& I, double h);
  static void isotropicRotation(Quat& q, const Vec3& w, double h);
  // World angular velocity from L: w = R diag(1/I) R^T L.
  static Vec3 angularVelocity(const Quat& q, const Vec3& L, const Vec3& I);
  // Rotational kinetic energy 1/2 L . w (J).
  static double rotationalEnergy(const Quat& q, const Vec3& L, const Vec3& I);
};

}  // namespace facet
