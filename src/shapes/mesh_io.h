// Particle and wall meshes from files: assimp reads them (the only place that includes
// assimp), we weld, check and orient the triangles, and the particle shape is their convex
// hull. Also writes shapes as OBJ with polygon faces. Lengths in the file are multiplied by
// `scale` to give metres.
#pragma once
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/polyhedron.h"

namespace facet {

// A file that cannot serve as a shape; what() names the file and the reason.
struct MeshError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TriangleMesh {
  std::vector<Vec3> verts;               // (m), welded
  std::vector<std::array<int, 3>> tris;  // counter-clockwise seen from outside once oriented
};

struct MeshShape {
  std::string path;
  ConvexPolyhedron hull;       // the particle shape (file frame, metres)
  double mesh_volume = 0;      // volume enclosed by the oriented mesh (m^3)
  double hull_volume = 0;      // (m^3)
  double rounding_radius = 0;  // declared by a facet-written core file, else 0 (m)
  bool declares_core = false;  // the file is the core of a rounded shape
  int file_vertices = 0;       // vertices before welding
  int welded_vertices = 0;
  int triangles = 0;
  int hull_vertices = 0;              // corners of the hull, the shape the contact layer works with
  std::vector<std::string> warnings;  // non-convex, re-oriented winding, dropped triangles
};

// Reads OBJ, STL (ASCII and binary), OFF and whatever else assimp knows, and PLY (ASCII and
// binary, either byte order) with facet's own reader, which checks every count and index. Throws
// MeshError for a missing, unreadable, empty, open, non-manifold, too small or flat mesh.
// `closed` false accepts open surfaces (wall meshes such as a funnel).
TriangleMesh readTriangleMesh(const std::string& path, double scale = 1.0,
                              int* file_vertices = nullptr, bool closed = true);
// readTriangleMesh + orientation check + hull. A non-convex mesh becomes its hull with a
// warning that gives the volume the hull adds. A hull of more than kManyHullVertices
// corners gets a warning (each contact costs in proportion), more than kMaxHullVertices
// is refused: simplify such a mesh first.
constexpr int kManyHullVertices = 1000;
constexpr int kMaxHullVertices = 20000;
MeshShape loadMeshShape(const std::string& path, double scale = 1.0);

// Writes `p` as an OBJ (metres, polygon faces counter-clockwise from outside) through a
// temporary file renamed into place. `header` lines become comments; a rounding radius > 0
// marks the file as the core of a rounded shape, which loadMeshShape reads back.
void writeObj(const std::string& path, const ConvexPolyhedron& p,
              const std::vector<std::string>& header, double rounding_radius = 0);

}  // namespace facet
