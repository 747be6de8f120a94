// Continuity of the two polyhedral normal-force laws: the seed's per-point springs and the
// patch law (collision/patch.h).
#include <catch2/catch.hpp>
#include <cmath>

#include "bench/scenarios.h"
#include "collision/exact_manifold.h"
#include "collision/patch.h"
#include "core/simulator.h"

using namespace facet;

namespace {

struct Cubes {
  Shape s;
  Cubes() {
    Model m;
    s = m.shapes[addSeedDieShape(m, DieKind::D6)];
  }
};

// A rounded d6 of the seed's material over a floor at z = 0, in the simulator's own contact
// path (detection, patch and point laws and their blend by face tilt).
struct DieOnFloor {
  Model m;
  int die = 0;
  DieOnFloor() {
    const int wall = m.addMaterial(seedWallMaterial(false));
    m.addWall(m.addShape(makePlane()), wall, Vec3::Zero());
    die = m.addParticle(addSeedDieShape(m, DieKind::D6),
                        m.addMaterial(seedDiceMaterial(DieKind::D6)));
    m.options.patch_law = PatchLaw::Area;
    m.finalize();
  }
  // The floor's normal force on the die at rest at pose (x, q), per kn (m).
  double forcePerKn(const Vec3& x, const Quat& q) const {
    Simulator sim(m);
    sim.setPose(die, x, q);
    sim.computeForces();
    return sim.contactForce(die).z() / m.pairs().get(0, 1).kn;
  }
};

}  // namespace

TEST_CASE("patch law: yaw between two faces does not change the stiffness; the seed's does",
          "[patch]") {
  Cubes c;
  const double delta = 1e-4, h = c.s.core.inradius() + c.s.sweep_radius;
  PosedPolyhedron A, B;
  double lo = 1e300, hi = 0;
  for (int deg = 0; deg <= 90; ++deg) {
    // B on top: A is body a, so the normal points up (a -> b).
    posePolyhedron(c.s.core, c.s.sweep_radius,
                   Quat(Eigen::AngleAxisd(deg * kPi / 180, Vec3::UnitZ())),
                   Vec3(0, 0, 2 * h - delta), B);
    posePolyhedron(c.s.core, c.s.sweep_radius, Quat::Identity(), Vec3::Zero(), A);
    std::vector<ContactPoint> v;
    roundedPairContacts(A, B, Vec3::UnitZ(), 0.0, v);
    double pts = 0;
    for (const auto& p : v) pts += p.depth;
    Patch pa;
    REQUIRE(facePatch(A, &B, Vec3::Zero(), 0, Vec3::UnitZ(), 0.02, 0.05, pa));
    const double patch = pa.corners * pa.mean_depth;
    CHECK(std::abs(patch - 4 * delta) < 1e-12);
    lo = std::min(lo, pts), hi = std::max(hi, pts);
  }
  INFO("per-point law: sum of depths from " << lo << " to " << hi << " m");
  CHECK(hi / lo > 1.5);  // the seed's stiffness follows the corner count (4 to 8)
}

TEST_CASE("patch law: a sliding face that gains corners keeps a continuous force", "[patch]") {
  Cubes c;
  const double delta = 1e-4, h = c.s.core.inradius() + c.s.sweep_radius;
  PosedPolyhedron A, B;
  posePolyhedron(c.s.core, c.s.sweep_radius, Quat::Identity(), Vec3::Zero(), A);
  const Quat yaw(Eigen::AngleAxisd(0.5, Vec3::UnitZ()));
  double prevPts = -1, prevPatch = -1, jumpPts = 0, jumpPatch = 0;
  for (double x = 0; x < 0.016; x += 2e-6) {
    posePolyhedron(c.s.core, c.s.sweep_radius, yaw, Vec3(x, 0.3 * x, 2 * h - delta), B);
    std::vector<ContactPoint> v;
    roundedPairContacts(A, B, Vec3::UnitZ(), 0.0, v);
    double pts = 0;
    for (const auto& p : v) pts += p.depth;
    Patch pa;
    const double patch = facePatch(A, &B, Vec3::Zero(), 0, Vec3::UnitZ(), 0.02, 0.05, pa)
                             ? pa.corners * pa.mean_depth
                             : 0;
    if (prevPts > 0 && pts > 0) jumpPts = std::max(jumpPts, std::abs(pts - prevPts) / prevPts);
    if (prevPatch > 0 && patch > 0)
      jumpPatch = std::max(jumpPatch, std::abs(patch - prevPatch) / prevPatch);
    prevPts = pts, prevPatch = patch;
  }
  INFO("largest step-to-step change over 2 um of sliding: per-point " << jumpPts << ", patch "
                                                                      << jumpPatch);
  CHECK(jumpPts > 0.1);     // the seed's law jumps as corners appear
  CHECK(jumpPatch < 1e-9);  // parallel faces: the patch law's force does not change at all
}

TEST_CASE("patch law: a face tilting off a wall hands over to the point law continuously",
          "[patch]") {
  Cubes c;
  const DieOnFloor floor;
  const double delta = 1e-4;
  double prev = -1, jump = 0;
  for (double tilt = 0; tilt < 0.08; tilt += 2e-5) {
    const Quat q(Eigen::AngleAxisd(tilt, Vec3::UnitX()));
    double zmin = 1e300;
    for (const Vec3& v : c.s.core.verts()) zmin = std::min(zmin, (q * v).z());
    const double blended = floor.forcePerKn(Vec3(0, 0, -zmin + c.s.sweep_radius - delta), q);
    if (prev > 0) jump = std::max(jump, std::abs(blended - prev) / prev);
    prev = blended;
  }
  INFO("largest relative change per 2e-5 rad of tilt: " << jump);
  CHECK(jump < 0.01);
}

TEST_CASE("patch law: a d10 on its kite pushes at the kite's area centroid", "[patch]") {
  Model m;
  const Shape s = m.shapes[addSeedDieShape(m, DieKind::D10)];
  const PolyFace& f = s.core.faces()[0];
  const Quat q = Quat::FromTwoVectors(f.normal, -Vec3::UnitZ());
  PosedPolyhedron A;
  double zmin = 1e300;
  for (const Vec3& v : s.core.verts()) zmin = std::min(zmin, (q * v).z());
  posePolyhedron(s.core, s.sweep_radius, q, Vec3(0, 0, -zmin + s.sweep_radius - 1e-5), A);
  Patch p;
  REQUIRE(facePatch(A, nullptr, Vec3::UnitZ(), 0.0, -Vec3::UnitZ(), 0.02, 0.05, p));
  // Area centroid of the kite (fan of triangles) and the mean of its corners.
  Vec3 c = Vec3::Zero(), mean = Vec3::Zero();
  double area = 0;
  const auto& vs = f.verts;
  for (size_t k = 1; k + 1 < vs.size(); ++k) {
    const Vec3 a = A.verts[vs[0]], b = A.verts[vs[k]], d = A.verts[vs[k + 1]];
    const double at = 0.5 * (b - a).cross(d - a).norm();
    c += at * (a + b + d) / 3;
    area += at;
  }
  c /= area;
  for (int v : vs) mean += A.verts[v] / 4.0;
  INFO("area centroid " << c.transpose() << ", corner mean " << mean.transpose() << ", com "
                        << A.verts.size());
  CHECK(std::hypot(p.center.x() - c.x(), p.center.y() - c.y()) < 1e-12);
  CHECK(std::hypot(mean.x() - c.x(), mean.y() - c.y()) >
        1e-4);  // the seed's resultant is elsewhere
}
