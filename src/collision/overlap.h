// The exact intersection of two sharp convex polyhedra: what an energy of the overlap volume
// needs (issue 14's contact law, after Feng and co-workers, Comput. Methods Appl. Mech. Engrg.
// 205-208 (2012) 169-177).
//
// With A and B posed in the world, the overlap O = A n B is a convex polytope whose boundary
// is the part of A's boundary inside B and the part of B's boundary inside A. Moving B by a
// small translation d changes the volume by dV = S_B . d, and rotating it by a small angle
// theta about a point c by dV = theta . (M_B - c x S_B), where
//   S_B = integral over (boundary of B inside A) of n_B dA     (the vector area, m^2)
//   M_B = integral over (boundary of B inside A) of x x n_B dA (m^3)
// and likewise for A. The two pieces close a surface, so S_A = -S_B: each is the vector area
// of the curve where the two surfaces cross. An energy W = w(V) therefore gives B the force
// -w'(V) S_B and the torque about its centre c_B -w'(V) (M_B - c_B x S_B), exactly the
// gradient of W: the work the contact does is exact and no energy appears.
#pragma once
#include "collision/contact.h"
#include "geometry/overlap.h"

namespace facet {

// The overlap of two sharp posed polyhedra (their rounding radius is ignored). Faces of A
// and B in one plane with the same outward normal are counted once (as A's).
// `prefilter = false`: the first implementation's order of work, the same result (for
// `facet bench overlap` and its test). With `gap`, a pair found apart by a face plane of
// either (the other wholly beyond it) gets a lower bound on their distance there (m; left as
// it was otherwise).
Overlap polyhedronOverlap(const PosedPolyhedron& a, const PosedPolyhedron& b, bool prefilter = true,
                          double* gap = nullptr);

// The overlap of a sharp posed polyhedron A with the half-space n . x <= offset (a plane
// wall, B): S_B is the wall's area inside A times n.
Overlap halfSpaceOverlap(const PosedPolyhedron& a, const Vec3& n, double offset);

}  // namespace facet
