// Closed convex triangle meshes of known shape, from a few to a few hundred thousand
// vertices: the hull's test and benchmark inputs (tests/test_hull.cpp, facet bench hull).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "geometry/mass_properties.h"

namespace facet {

struct Tessellation {
  std::string name;
  std::vector<Vec3> points;                   // (m)
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
  int corners = 0;  // points that are corners of the solid (the rest lie on faces)
};

// Latitude-longitude sphere of radius r (m): `rings` bands from pole to pole, `segments`
// around; (rings - 1) segments + 2 points, the bands' quads are planar trapezoids.
Tessellation uvSphere(double r, int rings, int segments);
// Icosahedron subdivided `levels` times, points pushed onto the sphere of radius r (m).
Tessellation icosphere(double r, int levels);
// Prism of a regular `segments`-gon of circumradius r and height h (m); each cap is a fan
// about its centre point, which is not a corner.
Tessellation cylinder(double r, double h, int segments);
// Cube of edge a (m) with each face a `k` x `k` grid of squares: (k+1)^2 coplanar points a
// face, 8 corners.
Tessellation gridCube(double a, int k);

// Volume, first and second moments of the solid the triangles enclose (tetrahedra from the
// origin), computed from the triangles alone: the exact value for the tessellation.
Moments tessellationMoments(const Tessellation& t);

}  // namespace facet
