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
