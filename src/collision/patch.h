// The face-face contact patch of two polyhedra (or a polyhedron on a plane wall), for the
// continuous patch law.
//
// The seed model puts the same spring at every corner of the overlap polygon, so the pair's
// stiffness follows the corner count: it jumps when a sliding face gains a corner, varies
// with the relative yaw of two faces, and a kite face puts the resultant at the mean of its
// corners rather than under the centre of mass. The patch law instead treats the overlap as
// a bed of springs over the overlap polygon P (depth d(x) linear over it, clipped at d = 0):
//   force = C kn <d>,  <d> = (integral of d over P) / area(P),
// acting at the centre of pressure (integral of x d / integral of d), where C is the corner
// count of the smaller of the two faces. A die resting flat on a face has the same
// stiffness as in the seed model (C kn); every quantity is an integral over a polygon
// that changes continuously with the pose, so the force is continuous. The patch law holds
// fully while the two faces are within `tilt_full` of parallel and hands over smoothly to the
// per-point law by `tilt_off`.
#pragma once
#include "collision/contact.h"

namespace facet {

struct Patch {
  double weight = 0;      // blend: 1 = patch law, 0 = per-point law
  Vec3 normal;            // from a towards b (unit)
  Vec3 center;            // centre of pressure (m)
  double mean_depth = 0;  // area-weighted mean overlap <d> (m)
  double area = 0;        // overlap polygon area (m^2)
  double corners = 0;     // C (-)
};

// `n` is the pair's contact direction (a -> b). B may be null for a plane wall whose outward
// normal is `plane_m` (towards A) and offset `plane_c`. Returns false when the two nearest
// faces are not within tilt_off of parallel or the clipped polygon is empty.
bool facePatch(const PosedPolyhedron& A, const PosedPolyhedron* B, const Vec3& plane_m,
               double plane_c, const Vec3& n, double tilt_full, double tilt_off, Patch& out);

}  // namespace facet
