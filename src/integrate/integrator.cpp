#include "integrate/integrator.h"

#include <cmath>

namespace facet {
namespace {

// Rotation about body axis k by angle phi: q <- q * R_k(phi); body-frame L components
// rotate the other way.
inline void rotateAbout(int k, double phi, Quat& q, Vec3& Lb) {
  const double c = std::cos(phi), s = std::sin(phi);
  const double ch = std::cos(phi / 2), sh = std::sin(phi / 2);
  Quat r(ch, 0, 0, 0);
  r.vec()[k] = sh;
  q = q * r;
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const double li = Lb[i], lj = Lb[j];
  Lb[i] = c * li + s * lj;
  Lb[j] = -s * li + c * lj;
}

}  // namespace

void RigidDrift::freeRotation(Quat& q, const Vec3& L, const Vec3& I, double h) {
  Vec3 Lb = q.conjugate() * L;
  rotateAbout(0, 0.5 * h * Lb[0] / I[0], q, Lb);
  rotateAbout(1, 0.5 * h * Lb[1] / I[1], q, Lb);
  rotateAbout(2, h * Lb[2] / I[2], q, Lb);
  rotateAbout(1, 0.5 * h * Lb[1] / I[1], q, Lb);
  rotateAbout(0, 0.5 * h * Lb[0] / I[0], q, Lb);
  q.normalize();
}

void RigidDrift::isotropicRotation(Quat& q, const Vec3& w, double h) {
  const double a = w.norm() * h;
  if (a == 0) return;
  const Vec3 ax = w.normalized();
  q = Quat(Eigen::AngleAxisd(a, ax)) * q;
  q.normalize();
}

Vec3 RigidDrift::angularVelocity(const Quat& q, const Vec3& L, const Vec3& I) {
  const Vec3 Lb = q.conjugate() * L;
  return q * Vec3(Lb[0] / I[0], Lb[1] / I[1], Lb[2] / I[2]);
}

double RigidDrift::rotationalEnergy(const Quat& q, const Vec3& L, const Vec3& I) {
  return 0.5 * L.dot(angularVelocity(q, L, I));
}

}  // namespace facet
