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

// A hull with more corners than the caller takes; `corners` counts the candidates of the
// first pass (at least the true count, usually equal).
struct HullTooLarge : HullError {
  explicit HullTooLarge(int n)
      : HullError("the hull keeps about " + std::to_string(n) + " vertices"), corners(n) {}
  int corners;
};

// Inputs of more points than this get a fast first pass that keeps only candidate corners.
constexpr int kHullPrepass = 2000;

// Computes the convex hull. `rel_tol` is the coplanarity tolerance relative to the
// point set's size. Throws HullError for fewer than 4 points or a flat/degenerate set, and
// HullTooLarge when `max_vertices` > 0 and the hull would keep more corners than that.
HullResult convexHull(const std::vector<Vec3>& points, double rel_tol = 1e-9, int max_vertices = 0);

}  // namespace facet
