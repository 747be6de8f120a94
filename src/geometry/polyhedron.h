// A convex polyhedron with explicit vertices, polygon faces and edges: the "core" of a
// particle shape. A rounded particle is the core swept by a sphere of radius r.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/types.h"

namespace facet {

struct PolyFace {
  std::vector<int> verts;      // counter-clockwise seen from outside
  Vec3 normal = Vec3::Zero();  // outward unit normal
  double offset = 0;           // normal . x = offset (m)
};

struct PolyEdge {
  int a = 0, b = 0;          // vertex indices
  int face0 = 0, face1 = 0;  // the two faces that meet here
};

class ConvexPolyhedron {
 public:
  ConvexPolyhedron() = default;
  // Builds the hull of `points`, merging triangles coplanar within rel_tol of the set's size
  // (read meshes carry 6- or 7-digit coordinates). Throws HullError when degenerate.
  static ConvexPolyhedron fromPoints(const std::vector<Vec3>& points, double rel_tol = 1e-9,
                                     int max_vertices = 0);

  const std::vector<Vec3>& verts() const { return verts_; }
  const std::vector<PolyFace>& faces() const { return faces_; }
  const std::vector<PolyEdge>& edges() const { return edges_; }
  // Faces around vertex v, ordered counter-clockwise seen from outside.
  const std::vector<int>& vertexFaces(int v) const { return vertFaces_[v]; }
  // Edge index of the k-th boundary edge (verts[k] -> verts[k+1]) of face f.
  const std::vector<int>& faceEdges(int f) const { return faceEdges_[f]; }
  int maxFaceVertices() const;
  // Bit f set for each face f around vertex v (cores of at most 64 faces; empty beyond).
  const std::vector<uint64_t>& vertexFaceBits() const { return vertexFaceBits_; }

  // Rigid transform of every vertex: x -> R x + t (rebuilds normals and offsets).
  ConvexPolyhedron transformed(const Mat3& R, const Vec3& t) const;
  ConvexPolyhedron scaled(double s) const;
  double boundingRadius() const;  // max |v| about the local origin (m)
  // A ball holding every vertex: their centroid (local, m) and largest distance from it (m).
  const Vec3& vertexCentroid() const { return centroid_; }
  double vertexBound() const { return vertexBound_; }
  double inradius() const;     // min face offset about the local origin (m)
  double surfaceArea() const;  // (m^2)
  // Integral of mean curvature: sum over edges of length * exterior dihedral angle / 2 (m).
  double meanCurvatureIntegral() const;
  double faceArea(int f) const;

 private:
  void build();
  std::vector<Vec3> verts_;
  std::vector<PolyFace> faces_;
  std::vector<PolyEdge> edges_;
  std::vector<std::vector<int>> vertFaces_;
  std::vector<std::vector<int>> faceEdges_;
  std::vector<uint64_t> vertexFaceBits_;
  Vec3 centroid_ = Vec3::Zero();
  double vertexBound_ = 0;
  friend ConvexPolyhedron flatPolygon(const std::vector<Vec3>& corners);
};

// A flat convex polygon as a degenerate solid with two faces (front normal by the
// right-hand rule of the corner order, back face reversed): triangle-mesh wall pieces.
ConvexPolyhedron flatPolygon(const std::vector<Vec3>& corners);

}  // namespace facet
