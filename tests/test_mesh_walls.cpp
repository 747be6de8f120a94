// Mesh walls behave like the surface they tessellate: a sphere pressed into a triangulated
// plane feels one contact with the plane's force wherever it is, on a face, across an edge two
// triangles share, on a vertex six share, or beside an edge where the neighbour's edge is
// within reach at a slant (collide.cpp, meshContacts).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/simulator.h"
#include "run/runner.h"

using namespace facet;
using Catch::Matchers::WithinRel;

namespace {

std::string scratch(const std::string& name) {
  const std::string d = std::string(FACET_SCRATCH_DIR) + "/mesh_walls";
  std::filesystem::create_directories(d);
  return d + "/" + name;
}

// A plane z = 0 of n x n squares of side h (m), each cut into two triangles along a diagonal
// that alternates, so that interior vertices are shared by 4 or 8 triangles and edges run
// in three directions; as an OBJ file.
std::string gridPlane(int n, double h) {
  std::ostringstream o;
  o.precision(17);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      o << "v " << (i - 0.5 * n) * h << " " << (j - 0.5 * n) * h << " 0\n";
  auto at = [&](int i, int j) { return 1 + j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if ((i + j) % 2 == 0)
        o << "f " << a << " " << b << " " << c << "\nf " << a << " " << c << " " << d << "\n";
      else
        o << "f " << a << " " << b << " " << d << "\nf " << b << " " << c << " " << d << "\n";
    }
  return o.str();
}

struct PlaneRig {
  Scene sc;
  BuiltScene b;
  int ball = 0;
  PlaneRig() {
    const std::string mesh = scratch("grid_plane.obj");
    std::ofstream(mesh) << gridPlane(8, 0.02);
    const std::string scene = scratch("grid_plane.toml");
    std::ofstream(scene) << "[scene]\nname = \"grid\"\ndt = 1e-5\nstages = [\"run\"]\n"
                            "[[material]]\nname = \"ball\"\ndensity = 1000\nkn = 1e4\n"
                            "restitution = 0.5\nfriction = 0.3\n"
                            "[[particles]]\nname = \"ball\"\nshape = \"sphere\"\n"
                            "diameter = 0.01\ncount = 1\nmaterial = \"ball\"\n"
                            "positions = [[0.0, 0.0, 0.1]]\n"
                            "[[wall]]\ntype = \"mesh\"\nfile = \"grid_plane.obj\"\n"
                            "material = \"ball\"\n";
    sc = loadScene(scene);
    buildScene(sc, b);
    ball = b.particles[0];
  }
};

}  // namespace

TEST_CASE("mesh walls: a sphere on a triangulated plane feels the plane's force anywhere",
          "[mesh]") {
  PlaneRig rig;
  REQUIRE(rig.b.model.facets.size() == 128);
  const double R = 0.005, delta = 2e-5, kn = 1e4;
  // Along a path that crosses faces, edges in all three directions and vertices shared by 4
  // and 8 triangles, and at chosen points: a vertex, an edge's midpoint, beside an edge
  // (0.1 mm: within reach of the neighbour's edge at a slant).
  std::vector<Vec3> at;
  for (int k = 0; k <= 400; ++k) {
    const double s = -0.06 + 0.12 * k / 400.0;
    at.push_back({s, 0.37 * s + 0.004, 0});
    at.push_back({s, 0.0, 0});  // along an edge line through vertices
  }
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(0.02, 0.02, 0), Vec3(0.01, 0, 0), Vec3(0.01, 0.01, 0),
                        Vec3(0.0201, 0.005, 0), Vec3(0.0099, 0.0101, 0)})
    at.push_back(p);
  int bad = 0;
  for (const Vec3& p : at) {
    Simulator sim(rig.b.model);
    sim.setPose(rig.ball, p + Vec3(0, 0, R - delta), Quat::Identity());
    sim.computeForces();
    const Vec3 F = sim.contactForce(rig.ball);
    const size_t pairs = sim.contactPairs().size();
    const bool ok = pairs == 1 && std::abs(F.z() - kn * delta) <= 1e-3 * kn * delta &&
                    std::hypot(F.x(), F.y()) <= 1e-3 * kn * delta;
    if (!ok && bad++ < 5)
      FAIL_CHECK("at (" << p.x() << ", " << p.y() << "): " << pairs << " contacts, force (" << F.x()
                        << ", " << F.y() << ", " << F.z() << ") N, the plane's " << kn * delta
                        << " N");
  }
  CHECK(bad == 0);
}

TEST_CASE("mesh walls: a sphere resting on a shared edge sinks as on a plane, not half as deep",
          "[mesh]") {
  // Without the mesh's topology the two triangles each pushed with the full spring: the
  // sphere rested at half the overlap m g / kn.
  PlaneRig rig;
  for (const Vec3& p : {Vec3(0.01, 0.0, 0), Vec3(0.0, 0.0, 0), Vec3(0.013, 0.007, 0)}) {
    Simulator sim(rig.b.model);
    sim.setPose(rig.ball, p + Vec3(0, 0, 0.0052), Quat::Identity());
    sim.run(0.6);
    const double m = 1000 * kPi / 6 * 1e-6;
    INFO("at (" << p.x() << ", " << p.y() << ")");
    CHECK_THAT(0.005 - sim.state().x[rig.ball].z(), WithinRel(m * 9.81 / 1e4, 1e-3));
  }
}

TEST_CASE("mesh walls: inside a finely triangulated cone a sphere feels the smooth cone's force",
          "[mesh]") {
  // A hopper cone of half-angle 30 degrees from 2 to 8.5 cm radius, 3000 segments around (a
  // facet's middle lies at most 4.7e-8 m inside the cone: 0.05 % of the overlap used), each
  // segment two long triangles, so that the sphere meets faces, the concave edges between
  // segments and the edges and vertices along the rims.
  const int n = 3000;
  const double a = 30 * kPi / 180, r0 = 0.02, r1 = 0.085, h = (r1 - r0) / std::tan(a);
  std::ostringstream o;
  o.precision(17);
  for (int k = 0; k < n; ++k) {
    const double t = 2 * kPi * k / n;
    o << "v " << r0 * std::cos(t) << " " << r0 * std::sin(t) << " 0\n";
    o << "v " << r1 * std::cos(t) << " " << r1 * std::sin(t) << " " << h << "\n";
  }
  for (int k = 0; k < n; ++k) {
    const int b0 = 1 + 2 * k, t0 = b0 + 1, b1 = 1 + 2 * ((k + 1) % n), t1 = b1 + 1;
    o << "f " << b0 << " " << b1 << " " << t1 << "\nf " << b0 << " " << t1 << " " << t0 << "\n";
  }
  std::ofstream(scratch("cone.obj")) << o.str();
  const std::string scene = scratch("cone.toml");
  std::ofstream(scene) << "[scene]\nname = \"cone\"\ndt = 1e-5\nstages = [\"run\"]\n"
                          "[[material]]\nname = \"ball\"\ndensity = 1000\nkn = 1e4\n"
                          "restitution = 0.5\nfriction = 0.3\n"
                          "[[particles]]\nname = \"ball\"\nshape = \"sphere\"\n"
                          "diameter = 0.01\ncount = 1\nmaterial = \"ball\"\n"
                          "positions = [[0.0, 0.0, 0.05]]\n"
                          "[[wall]]\ntype = \"mesh\"\nfile = \"cone.obj\"\nmaterial = \"ball\"\n";
  const Scene sc = loadScene(scene);
  BuiltScene b;
  buildScene(sc, b);
  REQUIRE(b.model.facets.size() == 2 * n);
  const int ball = b.particles[0];
  const double R = 0.005, delta = 1e-4, kn = 1e4;
  Simulator sim(b.model);
  int bad = 0, samples = 0;
  for (int i = 0; i < 37; ++i)
    for (double frac : {0.3, 0.5, 0.77}) {
      // On a vertex line, on a concave edge, on faces: azimuths at and between the segments.
      const double t = 2 * kPi * (i * 81.0 + 0.5 * (i % 3)) / n;
      const double z = frac * h, rho = r0 + z * std::tan(a);
      const Vec3 radial(std::cos(t), std::sin(t), 0);
      const Vec3 inward = -std::cos(a) * radial + std::sin(a) * Vec3::UnitZ();
      sim.setPose(ball, rho * radial + Vec3(0, 0, z) + inward * (R - delta), Quat::Identity());
      sim.computeForces();
      const Vec3 F = sim.contactForce(ball);
      ++samples;
      const bool ok = sim.contactPairs().size() == 1 &&
                      std::abs(F.norm() - kn * delta) <= 1e-3 * kn * delta &&
                      F.normalized().dot(inward) >= std::cos(2 * kPi / n);
      if (!ok && bad++ < 5)
        FAIL_CHECK("azimuth " << t << ", z " << z << ": " << sim.contactPairs().size()
                              << " contacts, |F| " << F.norm() << " N against the cone's "
                              << kn * delta << " N, off its normal by "
                              << std::acos(std::min(1.0, F.normalized().dot(inward))) << " rad");
    }
  CHECK(samples == 111);
  CHECK(bad == 0);
}

TEST_CASE("mesh walls: a scene of dice on a mesh is warned that each triangle pushes alone",
          "[mesh]") {
  // Polyhedra against a mesh still meet each triangle as a wall of its own (a rounded d6
  // resting across triangles of a flat mesh is pushed 2 to 6 times as hard as by a plane);
  // until that is handled, facet check says so, and says nothing for spheres.
  PlaneRig spheres;
  checkFit(spheres.sc, spheres.b);
  for (const std::string& w : spheres.b.warnings)
    CHECK_THAT(w, !Catch::Matchers::Contains("mesh wall"));
  const std::string scene = scratch("grid_dice.toml");
  std::ofstream(scene)
      << "[scene]\nname = \"grid_dice\"\ndt = 1e-5\nstages = [\"run\"]\n"
         "[[material]]\nname = \"m\"\ndensity = 1000\nkn = 1e4\n"
         "restitution = 0.5\nfriction = 0.3\n"
         "[[particles]]\nname = \"die\"\nshape = \"" FACET_SOURCE_DIR
         "/shapes/d6_rounded.obj\"\ncount = 1\nmaterial = \"m\"\n"
         "positions = [[0.0, 0.0, 0.1]]\n"
         "[[wall]]\ntype = \"mesh\"\nfile = \"grid_plane.obj\"\nmaterial = \"m\"\n";
  const Scene sc = loadScene(scene);
  BuiltScene b;
  buildScene(sc, b);
  checkFit(sc, b);
  bool warned = false;
  for (const std::string& w : b.warnings) warned |= w.find("mesh wall") != std::string::npos;
  CHECK(warned);
}
