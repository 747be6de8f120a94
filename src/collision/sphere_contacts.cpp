#include "collision/sphere_contacts.h"

#include <cmath>

#include "collision/exact_manifold.h"

namespace facet {

bool sphereSphere(const Vec3& xa, double ra, const Vec3& xb, double rb, double extra,
                  ContactPoint& c) {
  const Vec3 d = xb - xa;
  const double R = ra + rb + extra;
  const double d2 = d.squaredNorm();
  if (d2 >= R * R) return false;
  const double dist = std::sqrt(d2);
  c.normal = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
  c.depth = ra + rb - dist;
  c.point = xa + c.normal * (ra - 0.5 * c.depth);
  c.key = 0;
  return true;
}

bool spherePlane(const Vec3& xa, double ra, const Vec3& m, double offset, double extra,
                 ContactPoint& c) {
  const double h = m.dot(xa) - offset;
  const double depth = ra - h;
  if (depth <= -extra) return false;
  c.normal = -m;
  c.depth = depth;
  c.point = xa - m * (ra - 0.5 * depth);
  c.key = 0;
  return true;
}

bool spherePolyhedron(const Vec3& xa, double ra, const PosedPolyhedron& B, double extra,
                      ContactPoint& c) {
  const double R = ra + B.radius;
  // A face plane farther than R + extra: so is the core, which lies behind every face (a mesh
  // wall's long thin triangles have wide AABBs, so most of their candidate pairs end here).
  for (size_t f = 0; f < B.normals.size(); ++f)
    if (B.normals[f].dot(xa) - B.offsets[f] >= R + extra) return false;
  Vec3 q;
  int kind = 0, idx = 0;
  const double d = closestOnCore(B, xa, q, kind, idx);
  if (d >= R + extra) return false;
  if (d <= 1e-15) {  // centre inside the core: push out through the nearest face
    c.normal = -B.normals[idx];
  } else {
    c.normal = (q - xa) / d;
  }
  c.depth = R - d;
  c.point = xa + c.normal * (ra - 0.5 * c.depth);
  c.key = featureKey(FeatureKind::Single, kind, idx);
  return true;
}

}  // namespace facet
