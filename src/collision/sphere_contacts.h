// Closed-form contacts for spheres (no GJK): sphere-sphere, sphere-plane, sphere-polyhedron.
#pragma once
#include "collision/contact.h"

namespace facet {

// Each returns true and fills `c` when the depth exceeds -extra (m).
bool sphereSphere(const Vec3& xa, double ra, const Vec3& xb, double rb, double extra,
                  ContactPoint& c);
// Wall solid {x : m . x <= offset}; normal of the record = -m.
bool spherePlane(const Vec3& xa, double ra, const Vec3& m, double offset, double extra,
                 ContactPoint& c);
bool spherePolyhedron(const Vec3& xa, double ra, const PosedPolyhedron& B, double extra,
                      ContactPoint& c);

}  // namespace facet
