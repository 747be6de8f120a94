// Mesh walls behave like the surface they tessellate: a sphere pressed into a triangulated
// plane feels one contact with the plane's force wherever it is, on a face, across an edge two
// triangles share, on a vertex six share, or beside an edge where the neighbour's edge is
// within reach at a slant (collide.cpp, meshContacts).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/simulator.h"
#include "run/runner.h"

using namespace facet;
using Catch::Matchers::WithinRel;

namespace {

Quat about(const Vec3& axis, double deg) {
  return Quat(Eigen::AngleAxisd(deg * kPi / 180, axis.normalized()));
}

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

// A cone's inside: n segments around from radius r0 at z = 0 to r1, half-angle a (rad) from
// the vertical; each segment two long triangles; as scratch/cone.obj.
void writeCone(int n, double a, double r0, double r1) {
  const double h = (r1 - r0) / std::tan(a);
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
  writeCone(n, a, r0, r1);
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

namespace {

// A rounded d6 (the shape library's) and one wall, a mesh file or a plane; the die's force and
// torque pressed `delta` into the wall at x with the face, edge or corner `q` turns down.
struct DieRig {
  Scene sc;
  BuiltScene b;
  int die = 0;
  explicit DieRig(const std::string& wall) {
    const std::string scene =
        scratch("die_" + std::to_string(std::hash<std::string>{}(wall)) + ".toml");
    std::ofstream(scene) << "[scene]\nname = \"die\"\ndt = 1e-5\nstages = [\"run\"]\n"
                            "[[material]]\nname = \"m\"\ndensity = 1000\nkn = 1e4\n"
                            "restitution = 0.5\nfriction = 0.3\n"
                            "[[particles]]\nname = \"die\"\nshape = \"" FACET_SOURCE_DIR
                            "/shapes/d6_rounded.obj\"\ncount = 1\nmaterial = \"m\"\n"
                            "positions = [[0.0, 0.0, 0.1]]\n"
                         << wall;
    sc = loadScene(scene);
    buildScene(sc, b);
    die = b.particles[0];
  }
  // Force and torque with the die's lowest point along -n at `delta` past the plane n.x = c.
  std::pair<Vec3, Vec3> press(Simulator& sim, const Vec3& at, const Quat& q, const Vec3& n,
                              double delta) {
    const Shape& s = b.model.shapes[b.model.bodies[die].shape];
    double low = 1e300;
    for (const Vec3& v : s.core.verts()) low = std::min(low, n.dot(q * v));
    sim.setPose(die, at + n * (s.sweep_radius - low - delta), q);
    sim.computeForces();
    return {sim.contactForce(die), sim.contactTorque(die)};
  }
};

}  // namespace

TEST_CASE("mesh walls: a rounded die on a triangulated plane feels the plane's force", "[mesh]") {
  // Before, each triangle under the die pushed with the patch of its whole face: 2 to 6 times
  // the plane's force. Face down, on an edge and on a corner, at points across faces, edges
  // and vertices of the mesh.
  PlaneRig grid;  // writes grid_plane.obj
  DieRig mesh("[[wall]]\ntype = \"mesh\"\nfile = \"grid_plane.obj\"\nmaterial = \"m\"\n");
  DieRig plane(
      "[[wall]]\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n"
      "material = \"m\"\n");
  Simulator sm(mesh.b.model), sp(plane.b.model);
  const Quat turns[] = {Quat::Identity(), about(Vec3::UnitX(), 35), about(Vec3(1, 1, 0), 40)};
  int bad = 0, n = 0;
  for (int k = 0; k <= 60; ++k)
    for (const Quat& q : turns) {
      const Vec3 at(-0.05 + 0.1 * k / 60, 0.01 * std::sin(0.7 * k), 0);
      const auto [Fm, Tm] = mesh.press(sm, at, q, Vec3::UnitZ(), 3e-5);
      const auto [Fp, Tp] = plane.press(sp, at, q, Vec3::UnitZ(), 3e-5);
      ++n;
      const bool ok =
          (Fm - Fp).norm() <= 1e-3 * Fp.norm() && (Tm - Tp).norm() <= 1e-3 * Tp.norm() + 1e-9;
      if (!ok && bad++ < 5)
        FAIL_CHECK("at (" << at.x() << ", " << at.y() << "): mesh " << Fm.transpose()
                          << " N, plane " << Fp.transpose() << " N");
      if (ok) CHECK(Fp.z() > 0);
    }
  CHECK(n == 183);
  CHECK(bad == 0);
}

TEST_CASE("mesh walls: a rounded die in a triangulated V feels the two planes", "[mesh]") {
  // Two flat faces meeting at 100 degrees along the y axis (a valley, each face a grid of
  // triangles), a die resting in the valley against both, or on one face near the valley:
  // the force and torque of the two plane walls the faces lie in, within 0.1 %.
  const double tilt = 40 * kPi / 180;  // each face from the horizontal
  const Vec3 nl(std::sin(tilt), 0, std::cos(tilt)), nr(-std::sin(tilt), 0, std::cos(tilt));
  std::ostringstream o;
  o.precision(17);
  const int m = 6;
  const double len = 0.06;
  for (int j = 0; j <= m; ++j)
    for (int i = -m; i <= m; ++i) {
      const double u = len * i / m, y = len * (j - 0.5 * m) / m;
      o << "v " << u * std::cos(tilt) << " " << y << " " << std::abs(u) * std::sin(tilt) << "\n";
    }
  auto at = [&](int i, int j) { return 1 + j * (2 * m + 1) + (i + m); };
  for (int j = 0; j < m; ++j)
    for (int i = -m; i < m; ++i)
      o << "f " << at(i, j) << " " << at(i + 1, j) << " " << at(i + 1, j + 1) << "\nf " << at(i, j)
        << " " << at(i + 1, j + 1) << " " << at(i, j + 1) << "\n";
  std::ofstream(scratch("valley.obj")) << o.str();
  DieRig mesh("[[wall]]\ntype = \"mesh\"\nfile = \"valley.obj\"\nmaterial = \"m\"\n");
  std::ostringstream walls;
  walls.precision(17);
  for (const Vec3& n : {nl, nr})
    walls << "[[wall]]\ntype = \"plane\"\npoint = [0, 0, 0]\nnormal = [" << n.x() << ", 0, "
          << n.z() << "]\nmaterial = \"m\"\n";
  DieRig planes(walls.str());
  Simulator sm(mesh.b.model), sp(planes.b.model);
  // The die's pose: found against the planes (lowest along each normal), then pressed.
  const Shape& s = planes.b.model.shapes[planes.b.model.bodies[planes.die].shape];
  int bad = 0, count = 0;
  for (int k = 0; k < 24; ++k) {
    const Quat q = about(Vec3(std::sin(k), std::cos(2 * k), 0.5), 17.0 * k);
    // Where its surface touches both planes: solve for x-z of the centre, then press 3e-5 m.
    double hl = 1e300, hr = 1e300;
    for (const Vec3& v : s.core.verts())
      hl = std::min(hl, nl.dot(q * v)), hr = std::min(hr, nr.dot(q * v));
    const double cl = s.sweep_radius - hl - 3e-5, cr = s.sweep_radius - hr - 3e-5;  // n.x = c
    const double det = nl.x() * nr.z() - nl.z() * nr.x();
    Vec3 x((cl * nr.z() - cr * nl.z()) / det, 0.01 * std::sin(3.0 * k),
           (nl.x() * cr - nr.x() * cl) / det);
    if (k % 3 == 2) x += 0.02 * Vec3(std::cos(tilt), 0, std::sin(tilt));  // up the right face
    for (Simulator* sim : {&sm, &sp}) {
      sim->setPose(sim == &sm ? mesh.die : planes.die, x, q);
      sim->computeForces();
    }
    const Vec3 Fm = sm.contactForce(mesh.die), Fp = sp.contactForce(planes.die);
    const Vec3 Tm = sm.contactTorque(mesh.die), Tp = sp.contactTorque(planes.die);
    ++count;
    const bool ok = Fp.norm() > 0 && (Fm - Fp).norm() <= 1e-3 * Fp.norm() &&
                    (Tm - Tp).norm() <= 1e-3 * Tp.norm() + 1e-9;
    if (!ok && bad++ < 5)
      FAIL_CHECK("pose " << k << ": mesh " << Fm.transpose() << " N, planes " << Fp.transpose()
                         << " N; torques " << Tm.transpose() << ", " << Tp.transpose());
  }
  CHECK(count == 24);
  CHECK(bad == 0);
}

TEST_CASE(
    "mesh walls: rounded dice tumbling across a triangulated floor get the manifold of "
    "full enumeration every step",
    "[mesh][coherence]") {
  // The coherent manifold's shortlists (edge pairs and vertices carried over steps) against
  // every vertex and every edge pair, each step, where one side is a flat triangle (a thin
  // core, whose two faces bound the distance of the dice's vertices to it): five kinds of
  // die thrown spinning across the triangles' edges and vertices. (It fails when the
  // vertices' distance bound is overstated by 0.24 mm.)
  PlaneRig grid;  // writes grid_plane.obj
  const std::string scene = scratch("dice_on_grid.toml");
  std::ofstream out(scene);
  out << "[scene]\nname = \"dice_on_grid\"\ndt = 1e-5\nstages = [\"run\"]\n"
         "[method]\nmanifold = \"validate\"\n"
         "[[material]]\nname = \"m\"\ndensity = 1000\nkn = 1e4\nrestitution = 0.5\n"
         "friction = 0.3\n";
  const char* kinds[] = {"d4", "d6", "d8", "d10", "d20"};
  int k = 0;
  for (const char* d : kinds) {
    const std::string file = std::string(FACET_SOURCE_DIR) + "/shapes/" + d + "_rounded.obj";
    out << "[[particles]]\nname = \"" << d << "\"\nshape = \"" << file
        << "\"\ncount = 1\nmaterial = \"m\"\npositions = [[" << -0.05 + 0.02 * k << ", "
        << 0.01 * (k % 2) << ", 0.03]]\n";
    ++k;
  }
  out << "[[wall]]\ntype = \"mesh\"\nfile = \"grid_plane.obj\"\nmaterial = \"m\"\n";
  out.close();
  Scene sc = loadScene(scene);
  BuiltScene b;
  buildScene(sc, b);
  REQUIRE(b.model.options.manifold == ManifoldMethod::Validate);
  Simulator sim(b.model);
  for (size_t i = 0; i < b.particles.size(); ++i) {
    const int p = b.particles[i];
    const double t = 1.3 * static_cast<double>(i);
    const Quat q(Eigen::AngleAxisd(t, Vec3(std::sin(t), std::cos(t), 0.7).normalized()));
    sim.setPose(p, Vec3(-0.05 + 0.02 * static_cast<double>(i), 0.01 * (i % 2), 0.012), q);
    sim.setVelocity(p, Vec3(0.3, 0.1 * std::cos(t), -0.2));
    sim.setAngularVelocity(p, 15 * Vec3(std::cos(t), std::sin(t), 0.3));
  }
  long thin_pairs = 0;
  for (int step = 0; step < 10000; ++step) {
    INFO("step " << step);
    REQUIRE_NOTHROW(sim.step());
    for (const ContactPair& cp : sim.contactPairs())
      thin_pairs += b.model.shapes[b.model.bodies[cp.a].shape].thin ||
                    b.model.shapes[b.model.bodies[cp.b].shape].thin;
  }
  INFO(thin_pairs << " die-triangle contacts over the steps");
  CHECK(thin_pairs > 5 * 5000);  // on the floor more than half the time, not in the air
}
