// Convex hull of a point set, with coplanar triangles merged into polygon faces.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/types.h"

namespace facet {

struct HullFace {
  std::vector<int> verts;  // indices into HullResult::verts, counter-clockwise seen from outside
  Vec3 normal;             // outward unit normal
  double offset = 0;       // normal . x = offset on the face (m)
};

struct HullResult {
  std::vector<Vec3> verts;  // extreme points only (interior, coplanar and collinear ones dropped)
  std::vector<HullFace> faces;
};

struct HullError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Computes the convex hull. `rel_tol` is the coplanarity tolerance relative to the
// point set's size. Throws HullError for fewer than 4 points or a flat/degenerate set.
HullResult convexHull(const std::vector<Vec3>& points, double rel_tol = 1e-9);

}  // namespace facet
