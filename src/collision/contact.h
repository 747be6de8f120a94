// Plain contact records: what the collision layer hands to the contact laws.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/polyhedron.h"

namespace facet {

// Feature keys (22 bits): kind (2 bits) | feature of a (10 bits) | feature of b (10 bits).
enum class FeatureKind : uint32_t { Single = 0, VertexA = 1, VertexB = 2, EdgeEdge = 3 };
inline uint32_t featureKey(FeatureKind k, int fa, int fb) {
  return (static_cast<uint32_t>(k) << 20) | ((static_cast<uint32_t>(fa) & 0x3FF) << 10) |
         (static_cast<uint32_t>(fb) & 0x3FF);
}

struct ContactPoint {
  Vec3 point;    // midpoint of the overlap along the normal (m)
  Vec3 normal;   // unit, from body a towards body b
  double depth;  // overlap (m); negative: a gap still within the cohesion distance
  uint32_t key;  // feature key, stable while the same features touch
};

// The deepest of n points (index from 0; the first of equal depths).
inline int deepestPoint(const ContactPoint* pts, int n) {
  int deep = 0;
  for (int k = 1; k < n; ++k)
    if (pts[k].depth > pts[deep].depth) deep = k;
  return deep;
}

// A pair of bodies in contact and the range of its points in the contact list.
struct ContactPair {
  int a = 0, b = 0;  // body indices, a < b unless b is a wall
  int first = 0, count = 0;
  int plane = -1;  // >= 0: b, a mesh triangle, stands for a smooth stretch of its mesh, the
                   // plane Workspace::mesh_planes[plane] (see collide.cpp, meshPolyhedra)
  // Sharp polyhedra under the volume law (contact/volume_law.h): the index of the pair's
  // exact overlap in the step's list of them (Workspace::overlaps; kept out of the pair,
  // which every sphere contact copies: 24 bytes a pair instead of 160); its one point is
  // where damping and friction act, its depth the overlap's volume over the pair's
  // reference area.
  bool volume = false;
  int overlap = -1;
};

// A convex core placed in the world: vertices and face planes in world coordinates.
struct PosedPolyhedron {
  const ConvexPolyhedron* core = nullptr;
  double radius = 0;            // rounding radius (m)
  bool thin = false;            // a flat polygon: both faces solid
  std::vector<Vec3> verts;      // world (m)
  std::vector<Vec3> normals;    // world face normals
  std::vector<double> offsets;  // n . x = offset (m)
  // A ball holding the core: the vertices' centroid and their largest distance from it
  // (world, m; ConvexPolyhedron::vertexCentroid, vertexBound), widened by a relative 1e-12
  // against the rounding of the posed vertices.
  Vec3 centre = Vec3::Zero();
  double bound = 0;
};

void posePolyhedron(const ConvexPolyhedron& core, double radius, const Quat& q, const Vec3& x,
                    PosedPolyhedron& out);

}  // namespace facet
