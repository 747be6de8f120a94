// Exact volume, centre of mass and inertia of sharp and rounded convex polyhedra.
//
// Sharp: divergence theorem over the triangles of each face (tetrahedra from the origin).
// Rounded (core swept by a sphere of radius r): the solid splits exactly into the core, one
// prism of height r on every face, one cylindrical wedge along every edge (angle = exterior
// dihedral angle) and one spherical sector at every vertex (bounded by the normal cone of
// the vertex). Core, prisms and wedges are integrated in closed form; the sector moments
// (integrals of 1, u and u u^T over a spherical polygon) use 7-point Gauss quadrature on a
// 6-times subdivided gnomonic map of each spherical triangle, accurate to about 1e-12
// relative. The volume therefore equals Steiner's V + S r + M r^2 + 4/3 pi r^3.
#pragma once
#include "geometry/polyhedron.h"

namespace facet {

// Raw moments of a solid of unit density about the frame origin.
struct Moments {
  double volume = 0;           // (m^3)
  Vec3 first = Vec3::Zero();   // integral of x dV (m^4)
  Mat3 second = Mat3::Zero();  // integral of x x^T dV (m^5)
  Moments& operator+=(const Moments& o) {
    volume += o.volume;
    first += o.first;
    second += o.second;
    return *this;
  }
};

struct MassProperties {
  double volume = 0;                        // (m^3)
  Vec3 com = Vec3::Zero();                  // centre of mass in the input frame (m)
  Mat3 inertiaPerDensity = Mat3::Zero();    // inertia about the com, input axes (m^5)
  Mat3 principalAxes = Mat3::Identity();    // columns: principal axes in the input frame (det +1)
  Vec3 principalPerDensity = Vec3::Zero();  // principal moments, ascending (m^5)
};

Moments polyhedronMoments(const ConvexPolyhedron& p);
Moments roundedPolyhedronMoments(const ConvexPolyhedron& core, double radius);
MassProperties massFromMoments(const Moments& m);

// Steiner's formula for the volume of the core swept by a sphere of radius r (m^3).
double steinerVolume(const ConvexPolyhedron& core, double radius);

}  // namespace facet
