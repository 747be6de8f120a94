// Twisting friction (contact/twist.h): the patch moments against closed forms, a d6 spun on
// a face stopping after the closed-form angle, and dropped spinning dice coming to rest under
// every friction option and patch law (issue 14: before, they kept spinning for ever).
#include <catch2/catch.hpp>
#include <cmath>

#include "bench/scenarios.h"
#include "contact/twist.h"
#include "core/simulator.h"

using namespace facet;

namespace {

constexpr double g0 = 9.81;

std::vector<ContactPoint> pointsAt(const std::vector<Vec3>& ps) {
  std::vector<ContactPoint> out;
  for (const Vec3& p : ps) out.push_back({p, Vec3::UnitZ(), 1e-4, 0});
  return out;
}

// A die of the seed study on a floor plane, face f down at rest under its weight.
struct DieOnFloor {
  Model m;
  Shape shape;
  explicit DieOnFloor(DieKind kind, PatchLaw law, FrictionMode friction,
                      double rounding = kSeedEdgeRadius) {
    Model tmp;
    shape = tmp.shapes[addSeedDieShape(tmp, kind, rounding)];
    m.addMaterial(seedDiceMaterial(kind));
    m.addParticle(m.addShape(shape), 0);
    m.addWall(m.addShape(makePlane()), 0, Vec3::Zero());
    m.options.gravity = Vec3(0, 0, -g0);
    m.options.dt = 1e-5;
    m.options.patch_law = law;
    m.options.friction_mode = friction;
    m.finalize();
  }
};

// Dropped from 3 cm, tilted, spinning at 3 rad/s about the vertical and 1 rad/s about x:
// the orientation 0.5 s after the drop, and the state 1 s later.
struct Landed {
  Quat settled;
  State later;
};
Landed dropSpinning(const DieOnFloor& w) {
  Simulator sim(w.m);
  const Quat q(Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()));
  sim.setPose(0, Vec3(0, 0, 0.03 + w.shape.bounding_radius), q);
  sim.setAngularVelocity(0, Vec3(1, 0, 3));
  sim.run(0.5);
  const Quat q1 = sim.state().q[0];
  sim.run(1.0);
  return {q1, sim.state()};
}

const char* lawName(PatchLaw l) {
  return l == PatchLaw::Area ? "patch law area" : "patch law point";
}
const char* frictionName(FrictionMode f) {
  return f == FrictionMode::PerPair          ? "friction pair"
         : f == FrictionMode::PerPairDeepest ? "friction pair_deepest"
                                             : "friction point";
}

}  // namespace

TEST_CASE("twist: patch moments against closed forms", "[twist]") {
  // A unit square about its centre: <r> = (sqrt 2 + asinh 1) / 6, <r^2> = 1/6; about a
  // corner: twice <r>, <r^2> = 2/3.
  const auto sq = pointsAt({{-0.5, -0.5, 0}, {0.5, -0.5, 0}, {0.5, 0.5, 0}, {-0.5, 0.5, 0}});
  const double centre_r = (std::sqrt(2.0) + std::asinh(1.0)) / 6;
  PatchMoments m = patchMoments(sq.data(), 4, Vec3::Zero(), Vec3::UnitZ());
  CHECK(m.mean_r == Approx(centre_r).epsilon(1e-12));
  CHECK(m.mean_r2 == Approx(1.0 / 6).epsilon(1e-12));
  m = patchMoments(sq.data(), 4, Vec3(-0.5, -0.5, 0), Vec3::UnitZ());
  CHECK(m.mean_r == Approx(2 * centre_r).epsilon(1e-12));
  CHECK(m.mean_r2 == Approx(2.0 / 3).epsilon(1e-12));
  // The same square tilted out of the plane normal to n is projected; points inside the hull
  // and repeated ones change nothing.
  auto more = sq;
  more.push_back({Vec3(0.1, 0.2, 0), Vec3::UnitZ(), 0, 0});
  more.push_back(more[0]);
  for (auto& c : more) c.point.z() += 0.3 * c.point.x();
  m = patchMoments(more.data(), static_cast<int>(more.size()), Vec3::Zero(), Vec3::UnitZ());
  CHECK(m.mean_r == Approx(centre_r).epsilon(1e-12));
  // An equilateral triangle of side s about its centroid: <r^2> = s^2 / 12.
  const double s = 0.02, h = s * std::sqrt(3.0) / 2;
  const auto tri = pointsAt({{-s / 2, -h / 3, 0}, {s / 2, -h / 3, 0}, {0, 2 * h / 3, 0}});
  m = patchMoments(tri.data(), 3, Vec3::Zero(), Vec3::UnitZ());
  CHECK(m.mean_r2 == Approx(s * s / 12).epsilon(1e-12));
  // A segment of length L about its midpoint: <r> = L / 4, <r^2> = L^2 / 12; about a point
  // at distance d off its middle along the normal of the segment: <r^2> = d^2 + L^2 / 12.
  const auto seg = pointsAt({{0, 0, 0}, {0.01, 0, 0}});
  m = patchMoments(seg.data(), 2, Vec3(0.005, 0, 0), Vec3::UnitZ());
  CHECK(m.mean_r == Approx(0.0025).epsilon(1e-12));
  CHECK(m.mean_r2 == Approx(1e-4 / 12).epsilon(1e-12));
  m = patchMoments(seg.data(), 2, Vec3(0.005, 0.002, 0), Vec3::UnitZ());
  CHECK(m.mean_r2 == Approx(4e-6 + 1e-4 / 12).epsilon(1e-12));
  // One point: no patch. A disc: <r> = 2/3 R, <r^2> = R^2 / 2.
  CHECK_FALSE(patchMoments(seg.data(), 1, Vec3::Zero(), Vec3::UnitZ()).any());
  m = discMoments(kPi * 0.01 * 0.01);
  CHECK(m.mean_r == Approx(2.0 / 3 * 0.01).epsilon(1e-12));
  CHECK(m.mean_r2 == Approx(0.5e-4).epsilon(1e-12));
}

TEST_CASE("twist: a d6 spun on a face stops after the closed-form angle", "[twist]") {
  // Sliding about the centre of a uniformly pressed square face: the friction torque is
  // mu m g <r> with <r> = (sqrt 2 + asinh 1) / 6 of the core's edge, so the die turns
  // theta = I w0^2 / (2 mu m g <r>) before it stops. Within 2 % (the spring's elastic
  // angle and the patch's damping are below 1e-4 of it).
  for (PatchLaw law : {PatchLaw::Area, PatchLaw::PerPoint}) {
    DieOnFloor w(DieKind::D6, law, FrictionMode::PerPair);
    const Shape& s = w.shape;
    // Face 0 down, resting at its static overlap.
    const Quat q = Quat::FromTwoVectors(s.core.faces()[0].normal, -Vec3::UnitZ());
    double zmin = 1e300;
    for (const Vec3& v : s.core.verts()) zmin = std::min(zmin, (q * v).z());
    const double mass = w.m.bodies[0].mass;
    const Vec3 x0(0, 0, -zmin + s.sweep_radius - mass * g0 / (4 * 5e4));
    Simulator sim(w.m);
    sim.setPose(0, x0, q);
    const double w0 = 20;  // rad/s about the vertical, from the start (the energy guard's budget)
    sim.setAngularVelocity(0, Vec3(0, 0, w0));
    const Quat q_start = sim.state().q[0];
    double t = 0;
    while (std::abs(sim.state().w[0].z()) > 1e-3 && t < 2) sim.run(1e-3), t += 1e-3;
    const double turned = sim.state().q[0].angularDistance(q_start);
    // The core face's edge: the distance between two vertices of face 0 next to each other.
    const auto& fv = s.core.faces()[0].verts;
    const double edge = (s.core.verts()[fv[1]] - s.core.verts()[fv[0]]).norm();
    const double r_mean = edge * (std::sqrt(2.0) + std::asinh(1.0)) / 6;
    const double I = w.m.bodies[0].inertia.z();
    const double mu = seedDiceMaterial(DieKind::D6).friction;
    const double expected = I * w0 * w0 / (2 * mu * mass * g0 * r_mean);
    INFO(lawName(law) << ": turned " << turned << " rad in " << t << " s, closed form " << expected
                      << " rad");
    CHECK(std::abs(sim.state().w[0].z()) <= 1e-3);
    CHECK(turned == Approx(expected).epsilon(0.02));
  }
}

TEST_CASE("twist: dropped spinning dice come to rest under every friction option", "[twist]") {
  // Each die dropped from 3 cm, tilted, spinning at 3 rad/s about the vertical and 1 rad/s
  // about a horizontal axis; after it lands and settles (0.5 s), it must not turn by more
  // than 1e-3 rad over the next 1 s, nor spin faster than 1e-2 rad/s at its end (the limit of
  // the resting dice's test). Before twisting friction the d10, d4 and d20 kept
  // spinning at 0.07-0.28 rad/s under friction "pair".
  for (PatchLaw law : {PatchLaw::Area, PatchLaw::PerPoint}) {
    for (FrictionMode fr :
         {FrictionMode::PerPair, FrictionMode::PerPairDeepest, FrictionMode::PerPoint}) {
      for (DieKind kind : {DieKind::D4, DieKind::D6, DieKind::D10, DieKind::D20}) {
        const Landed l = dropSpinning(DieOnFloor(kind, law, fr));
        const double turned = l.later.q[0].angularDistance(l.settled);
        INFO(seedDie(kind).name << ", " << lawName(law) << ", " << frictionName(fr) << ": turned "
                                << turned << " rad from 0.5 to 1.5 s, spin now "
                                << l.later.w[0].norm() << " rad/s");
        CHECK(turned < 1e-3);
        CHECK(l.later.w[0].norm() < 1e-2);  // what is left rings, it does not turn
      }
    }
  }
}

TEST_CASE("twist: sharp dice (the volume law) stop spinning too", "[twist][sharp]") {
  // The volume law takes the overlap's section as a disc of its vector area |S|: a sharp d6
  // pressed flat has |S| = the face's area a, so it turns I w0^2 / (2 mu m g <r>) with
  // <r> = 2/3 sqrt(a / pi) before it stops (within 2 %). Then each sharp die dropped
  // spinning, as above, comes to rest.
  {
    DieOnFloor w(DieKind::D6, PatchLaw::Area, FrictionMode::PerPair, 0.0);
    const Shape& s = w.shape;
    const Quat q = Quat::FromTwoVectors(s.core.faces()[0].normal, -Vec3::UnitZ());
    double zmin = 1e300;
    for (const Vec3& v : s.core.verts()) zmin = std::min(zmin, (q * v).z());
    const auto& fv = s.core.faces()[0].verts;
    const double edge = (s.core.verts()[fv[1]] - s.core.verts()[fv[0]]).norm();
    const double mass = w.m.bodies[0].mass;
    // The volume law's static sink: kn (a / A)^2 d = m g with A = V^(2/3) = a for a cube.
    Simulator sim(w.m);
    sim.setPose(0, Vec3(0, 0, -zmin - mass * g0 / 5e4), q);
    const double w0 = 20;
    sim.setAngularVelocity(0, Vec3(0, 0, w0));
    const Quat q_start = sim.state().q[0];
    double t = 0;
    while (std::abs(sim.state().w[0].z()) > 1e-3 && t < 2) sim.run(1e-3), t += 1e-3;
    const double turned = sim.state().q[0].angularDistance(q_start);
    const double r_mean = 2.0 / 3.0 * std::sqrt(edge * edge / kPi);
    const double mu = seedDiceMaterial(DieKind::D6).friction;
    const double expected = w.m.bodies[0].inertia.z() * w0 * w0 / (2 * mu * mass * g0 * r_mean);
    INFO("sharp d6: turned " << turned << " rad in " << t << " s, closed form " << expected);
    CHECK(std::abs(sim.state().w[0].z()) <= 1e-3);
    CHECK(turned == Approx(expected).epsilon(0.02));
  }
  // The turn about the vertical is what twisting friction stops: the sharp d20 still rocks
  // about a horizontal axis for a while (up to 1e-2 rad/s, dying out by 3 s), the volume
  // law's lack of rocking stiffness while a face is pressed flat (contact/volume_law.h).
  for (DieKind kind : {DieKind::D4, DieKind::D6, DieKind::D10, DieKind::D20}) {
    const Landed l = dropSpinning(DieOnFloor(kind, PatchLaw::Area, FrictionMode::PerPair, 0.0));
    const Quat dq = l.later.q[0] * l.settled.conjugate();
    const double yaw = std::abs(2 * std::atan2(dq.z(), dq.w()));  // the twist about z
    INFO("sharp " << seedDie(kind).name << ": turned " << yaw << " rad about the vertical from "
                  << "0.5 to 1.5 s, spin about it " << l.later.w[0].z() << " rad/s");
    CHECK(std::min(yaw, 2 * kPi - yaw) < 1e-3);
    CHECK(std::abs(l.later.w[0].z()) < 1e-3);
  }
}
