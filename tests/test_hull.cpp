// The convex hull (Qhull through geometry/hull.cpp) against tessellations of known volume
// and moments, from 8 to about 100 000 points, and the mesh loader on fine meshes.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "bench/tessellations.h"
#include "geometry/hull.h"
#include "geometry/mass_properties.h"
#include "shapes/mesh_io.h"

using namespace facet;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

std::string scratch(const std::string& name) {
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/hull";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

// The hull's moments against the tessellation's own, to `rel` of their scale.
void checkMoments(const ConvexPolyhedron& hull, const Tessellation& t, double rel) {
  const Moments want = tessellationMoments(t);
  const Moments got = polyhedronMoments(hull);
  REQUIRE(want.volume > 0);
  CHECK_THAT(got.volume, WithinRel(want.volume, rel));
  const double l = std::cbrt(want.volume);
  for (int k = 0; k < 3; ++k)
    CHECK_THAT(got.first[k], WithinAbs(want.first[k], rel * want.volume * l));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      CHECK_THAT(got.second(i, j), WithinAbs(want.second(i, j), rel * want.volume * l * l));
}

void writeBinaryStl(const std::string& path, const Tessellation& t, double unit) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = "facet test tessellation";
  out.write(header, 80);
  const uint32_t n = static_cast<uint32_t>(t.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& f : t.triangles) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) rec[3 + 3 * k + c] = static_cast<float>(t.points[f[k]][c] / unit);
    out.write(reinterpret_cast<const char*>(rec), sizeof rec);
    const uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

}  // namespace

TEST_CASE(
    "hull: spheres, cylinders and cubes of 8 to 100 000 points keep every corner and "
    "the tessellation's volume and moments to 1e-9",
    "[hull]") {
  std::vector<Tessellation> cases = {
      gridCube(0.01, 1),       gridCube(0.01, 40),       icosphere(0.01, 0),
      icosphere(0.01, 2),      icosphere(0.01, 4),       icosphere(0.01, 6),
      uvSphere(0.01, 4, 3),    uvSphere(0.01, 70, 110),  uvSphere(0.01, 250, 400),
      cylinder(0.01, 0.02, 5), cylinder(0.01, 0.02, 64), cylinder(0.01, 0.02, 5000)};
  for (const Tessellation& t : cases) {
    INFO(t.name << ", " << t.points.size() << " points");
    const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(t.points);
    CHECK(static_cast<int>(h.verts().size()) == t.corners);
    checkMoments(h, t, 1e-9);
    // Every face is planar and every point lies inside every face's plane.
    const double eps = 1e-9 * 0.02;
    for (const PolyFace& f : h.faces()) {
      REQUIRE(f.verts.size() >= 3);
      for (int v : f.verts) CHECK(std::abs(f.normal.dot(h.verts()[v]) - f.offset) < eps);
    }
    if (t.points.size() <= 3000)
      for (const PolyFace& f : h.faces())
        for (const Vec3& p : t.points) CHECK(f.normal.dot(p) - f.offset < eps);
  }
  // Coplanar faces merge into polygons: the grid cube's 6 squares, the cylinder's 2 caps.
  CHECK(ConvexPolyhedron::fromPoints(gridCube(0.01, 40).points).faces().size() == 6);
  CHECK(ConvexPolyhedron::fromPoints(cylinder(0.01, 0.02, 64).points).faces().size() == 66);
  // The UV sphere's bands are planar trapezoids: (rings - 2) segments quads, 2 segments triangles.
  CHECK(ConvexPolyhedron::fromPoints(uvSphere(0.01, 70, 110).points).faces().size() ==
        68 * 110 + 2 * 110);
}

TEST_CASE("hull: the same points in another order give the same polyhedron", "[hull]") {
  Tessellation t = icosphere(0.01, 2);
  const HullResult a = convexHull(t.points);
  std::vector<Vec3> shuffled(t.points.rbegin(), t.points.rend());
  const HullResult b = convexHull(shuffled);
  REQUIRE(a.faces.size() == b.faces.size());
  // Output vertices follow the input order, so the reversed input reverses them.
  const int n = static_cast<int>(a.verts.size());
  for (int i = 0; i < n; ++i) CHECK(a.verts[i] == b.verts[n - 1 - i]);
}

TEST_CASE("hull: flat, collinear and too few points are refused", "[hull]") {
  CHECK_THROWS_WITH(convexHull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), Contains("at least 4"));
  CHECK_THROWS_WITH(convexHull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.2, 0}}),
                    Contains("flat"));
  CHECK_THROWS_WITH(convexHull({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}), Contains("flat"));
  CHECK_THROWS_WITH(convexHull({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}}), Contains("equal"));
}

TEST_CASE(
    "meshes: a fine UV sphere in a binary STL (float32, millimetres) loads with the "
    "tessellation's volume and equal principal moments",
    "[hull][shapes]") {
  // The case that once gave a negative hull volume: r = 1 cm, 70 x 110 segments, 7592 points.
  const Tessellation t = uvSphere(0.01, 70, 110);
  const std::string path = scratch("uv_sphere_70x110.stl");
  writeBinaryStl(path, t, 1e-3);
  const MeshShape m = loadMeshShape(path, 1e-3);
  CHECK(m.welded_vertices == 7592);
  // The loader's tolerance (2e-6 of the size, for float32 files) lets the hull drop points
  // closer than 70 nm to the hull of the others: some near the poles, where the rings crowd.
  CHECK(m.hull_vertices > 0.97 * 7592);
  CHECK(m.hull_vertices <= 7592);
  // float32 coordinates (7 digits) and that tolerance move the moments by less than 1e-5.
  checkMoments(m.hull, t, 1e-5);
  CHECK_THAT(m.mesh_volume, WithinRel(tessellationMoments(t).volume, 1e-5));
  // The sphere's symmetry: two equal principal moments, the third (polar) close to them.
  const MassProperties mp = massFromMoments(polyhedronMoments(m.hull));
  const MassProperties want = massFromMoments(tessellationMoments(t));
  for (int k = 0; k < 3; ++k)
    CHECK_THAT(mp.principalPerDensity[k], WithinRel(want.principalPerDensity[k], 1e-5));
  REQUIRE(m.warnings.size() == 1);  // the count of hull vertices; no convexity warning
  CHECK_THAT(m.warnings[0], Contains(std::to_string(m.hull_vertices) + " vertices"));
}

TEST_CASE(
    "meshes: a particle mesh whose hull keeps more vertices than the contact layer "
    "takes is refused with the count",
    "[hull][shapes]") {
  const std::string path = scratch("uv_sphere_250x400.stl");
  writeBinaryStl(path, uvSphere(0.01, 250, 400), 1e-3);
  CHECK_THROWS_WITH(loadMeshShape(path, 1e-3),
                    Contains("vertices; a particle may have at most 20000"));
}
