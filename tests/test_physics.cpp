// Closed-form single-body physics: inclines, rolling, rolling resistance, dice at rest,
// a rising incline, cohesion, energy with e = 1, determinism.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bench/scenarios.h"
#include "core/simulator.h"
#include "io/snapshot.h"

using namespace facet;

namespace {

constexpr double g0 = 9.81;

Material mat(double mu, double e = 0.5, double mu_r = 0) {
  Material m;
  m.name = "m";
  m.density = 1340;
  m.kn = 5e4;
  m.restitution = e;
  m.friction = mu;
  m.rolling = mu_r;
  return m;
}

// One particle on a floor plane; `theta` tilts gravity (an incline of angle theta, downhill +x).
struct OnFloor {
  Model m;
  int body = 0;
  OnFloor(const Shape& s, const Material& material, double theta, double dt = 1e-5) {
    m.addMaterial(material);
    body = m.addParticle(m.addShape(s), 0);
    m.addWall(m.addShape(makePlane()), 0, Vec3::Zero());
    m.options.gravity = g0 * Vec3(std::sin(theta), 0, -std::cos(theta));
    m.options.dt = dt;
    m.finalize();
  }
};

Shape roundedCube() {
  Model tmp;
  return tmp.shapes[addSeedDieShape(tmp, DieKind::D6)];
}

// Places a polyhedral body with face f down, resting at overlap `overlap` on z = 0.
Quat faceDown(const Shape& s, int f) {
  return Quat::FromTwoVectors(s.core.faces()[f].normal, -Vec3::UnitZ());
}
double restHeight(const Shape& s, const Quat& q, double overlap) {
  double zmin = 1e300;
  for (const Vec3& v : s.core.verts()) zmin = std::min(zmin, (q * v).z());
  return -zmin + s.sweep_radius - overlap;
}

}  // namespace

TEST_CASE("a block on an incline sticks below tan(theta) = mu and slides at g(sin - mu cos) above",
          "[physics]") {
  const double mu = 0.28;
  for (FrictionMode mode :
       {FrictionMode::PerPair, FrictionMode::PerPoint, FrictionMode::PerPairDeepest}) {
    for (double deg : {10.0, 14.0, 20.0, 30.0}) {
      // The seed's deepest-point friction ratchets on a face (see world.cpp): tested sliding only.
      if (mode == FrictionMode::PerPairDeepest && deg < 25) continue;
      const double th = deg * kPi / 180;
      OnFloor w(roundedCube(), mat(mu), th);
      w.m.options.friction_mode = mode;
      Simulator sim(w.m);
      const Shape& s = w.m.shapes[0];
      const double mass = w.m.bodies[0].mass;
      sim.setPose(0,
                  Vec3(0, 0, restHeight(s, Quat::Identity(), mass * g0 * std::cos(th) / (4 * 5e4))),
                  Quat::Identity());
      sim.run(0.05);
      const double x1 = sim.state().x[0].x(), v1 = sim.state().v[0].x();
      sim.run(0.2);
      const double x2 = sim.state().x[0].x(), v2 = sim.state().v[0].x();
      INFO((mode == FrictionMode::PerPoint  ? "per point"
            : mode == FrictionMode::PerPair ? "per pair"
                                            : "per pair, deepest point")
           << ", " << deg << " deg: x moved " << x2 - x1 << " m, a " << (v2 - v1) / 0.2);
      if (std::tan(th) < mu) {
        CHECK(std::abs(x2 - x1) < 1e-6);
      } else {
        const double a = g0 * (std::sin(th) - mu * std::cos(th));
        CHECK(std::abs((v2 - v1) / 0.2 - a) < 0.01 * a);
      }
    }
  }
}

TEST_CASE("a sphere rolls down an incline at 5/7 g sin and slips above tan = 7/2 mu", "[physics]") {
  const double mu = 0.3, R = 0.01;
  const double th_c = std::atan(3.5 * mu);
  for (double th : {0.2, 0.9 * th_c, 1.1 * th_c, 1.3}) {
    OnFloor w(makeSphere(R), mat(mu), th);
    Simulator sim(w.m);
    const double mass = w.m.bodies[0].mass;
    sim.setPose(0, Vec3(0, 0, R - mass * g0 * std::cos(th) / 5e4), Quat::Identity());
    sim.run(0.02);
    const double v1 = sim.state().v[0].x(), w1 = sim.state().w[0].y();
    sim.run(0.1);
    const double a = (sim.state().v[0].x() - v1) / 0.1;
    const double alpha = (sim.state().w[0].y() - w1) / 0.1;
    const double slip = sim.state().v[0].x() - sim.state().w[0].y() * R;  // contact point speed
    INFO("theta " << th << " (critical " << th_c << "): a " << a << ", slip speed " << slip);
    if (th < th_c) {
      CHECK(std::abs(a - 5.0 / 7.0 * g0 * std::sin(th)) < 0.005 * a);
      CHECK(std::abs(slip) < 1e-3 * sim.state().v[0].x());
    } else {
      const double as = g0 * (std::sin(th) - mu * std::cos(th));
      CHECK(std::abs(a - as) < 0.005 * as);
      CHECK(std::abs(alpha - 2.5 * mu * g0 * std::cos(th) / R) < 0.005 * alpha);
      CHECK(slip > 0.01);
    }
  }
}

TEST_CASE("a sphere launched without spin reaches rolling at 5/7 of its speed", "[physics]") {
  for (double mu : {0.1, 0.5}) {
    OnFloor w(makeSphere(0.01), mat(mu), 0.0);
    Simulator sim(w.m);
    const double mass = w.m.bodies[0].mass;
    sim.setPose(0, Vec3(0, 0, 0.01 - mass * g0 / 5e4), Quat::Identity());
    sim.setVelocity(0, Vec3(1.0, 0, 0));
    sim.run(0.5);
    INFO("mu " << mu << ": final speed " << sim.state().v[0].x());
    CHECK(std::abs(sim.state().v[0].x() - 5.0 / 7.0) < 0.005 * 5.0 / 7.0);
  }
}

TEST_CASE("rolling resistance stops a rolling sphere in 7 v0^2 / (10 mu_r g)", "[physics]") {
  const double R = 0.01, mur = 0.02;
  for (double v0 : {0.1, 0.2}) {
    OnFloor w(makeSphere(R), mat(0.5, 0.5, mur), 0.0);
    Simulator sim(w.m);
    const double mass = w.m.bodies[0].mass;
    sim.setPose(0, Vec3(0, 0, R - mass * g0 / 5e4), Quat::Identity());
    sim.setVelocity(0, Vec3(v0, 0, 0));
    sim.setAngularVelocity(0, Vec3(0, v0 / R, 0));
    double t = 0;
    while (sim.state().v[0].x() > 1e-4 && t < 10) {
      sim.step();
      t += w.m.options.dt;
    }
    const double d = sim.state().x[0].x();
    const double expect = 0.7 * v0 * v0 / (mur * g0);
    INFO("v0 " << v0 << ": stopped after " << d << " m, predicted " << expect << " m");
    CHECK(std::abs(d - expect) < 0.01 * expect);
  }
}

TEST_CASE("each die resting on each of its faces stays still", "[physics]") {
  // Tolerances after 0.1 s: speed < 1e-4 m/s, spin < 1e-2 rad/s, horizontal drift < 1e-6 m;
  // rotation < 1e-5 rad for the regular dice. The d10's kite corners are not balanced under
  // the com: it settles tilted (checked < 2e-3 rad) and then stays.
  for (PatchLaw law : {PatchLaw::PerPoint, PatchLaw::Area}) {
    for (const DieSpec& d : seedDice()) {
      Model tmp;
      const Shape s = tmp.shapes[addSeedDieShape(tmp, d.kind)];
      for (int f = 0; f < static_cast<int>(s.core.faces().size()); ++f) {
        OnFloor w(s, seedDiceMaterial(d.kind), 0.0);
        w.m.options.patch_law = law;
        Simulator sim(w.m);
        const Quat q = faceDown(s, f);
        const double mass = w.m.bodies[0].mass;
        const int n = static_cast<int>(s.core.faces()[f].verts.size());
        const Vec3 x0(0, 0, restHeight(s, q, mass * g0 / (n * 5e4)));
        sim.setPose(0, x0, q);
        sim.run(0.1);
        const Vec3 dx = sim.state().x[0] - x0;
        const double rot = sim.state().q[0].angularDistance(q);
        INFO(d.name << " face " << f << (law == PatchLaw::Area ? " patch law" : " per-point law")
                    << ": drift " << dx.transpose() << " rotation " << rot);
        CHECK(sim.state().v[0].norm() < 1e-4);
        CHECK(sim.state().w[0].norm() < 1e-2);
        CHECK(std::hypot(dx.x(), dx.y()) < 1e-6);
        CHECK(rot < (d.kind == DieKind::D10 ? 2e-3 : 1e-5));
      }
    }
  }
}

TEST_CASE("a cube on a rising incline slides at tan = mu, or tips over its edge when mu is large",
          "[physics]") {
  const double rate = 0.1;  // rad/s
  for (double mu : {0.3, 1.5}) {
    Model m;
    m.addMaterial(mat(mu));
    const int cube = m.addParticle(addSeedDieShape(m, DieKind::D6), 0);
    Motion tilt;
    tilt.type = Motion::Rotation;
    tilt.axis = Vec3::UnitY();
    tilt.rate = -rate;  // the surface normal tilts towards -x, downhill is -x
    const int plane = m.addWall(m.addShape(makePlane()), 0, Vec3::Zero(), Quat::Identity(), tilt);
    m.options.dt = 2e-5;
    m.finalize();
    Simulator sim(m);
    const Shape& s = m.shapes[0];
    sim.setPose(cube, Vec3(0, 0, restHeight(s, Quat::Identity(), m.bodies[0].mass * g0 / 2e5)),
                Quat::Identity());
    double slide_at = -1, tip_at = -1;
    while (sim.state().time < 9 && slide_at < 0 && tip_at < 0) {
      sim.step();
      const Quat qp = sim.state().q[plane];
      const Vec3 local = qp.conjugate() * sim.state().x[cube];
      const double angle = rate * sim.state().time;
      if (std::abs(local.x()) > 1e-3) slide_at = angle;
      if (sim.state().q[cube].angularDistance(qp) > 0.1) tip_at = angle;
    }
    const double deg = 180 / kPi;
    // A rounded cube pivots on its rounded edge: the com passes over the contact when
    // tan(theta) = h / (h + r), h the core's half edge (41.1 deg for the seed's d6, not 45).
    const double h = s.core.inradius();
    const double tip = std::atan(h / (h + s.sweep_radius));
    INFO("mu " << mu << ": slides at " << slide_at * deg << " deg, tips at " << tip_at * deg
               << " deg");
    if (mu < 1) {
      CHECK(tip_at < 0);
      CHECK(slide_at * deg > std::atan(mu) * deg);
      CHECK(slide_at * deg < std::atan(mu) * deg + 1.5);
    } else {
      CHECK(slide_at < 0);
      CHECK(tip_at > tip);
      CHECK(tip_at * deg < tip * deg + 1.5);
    }
  }
}

TEST_CASE("cohesion: equilibrium overlap fc/kn, pull-off force fc, no energy gain", "[physics]") {
  const double R = 0.01;
  const double mass = 1340 * 4.0 / 3.0 * kPi * R * R * R;
  auto hang = [&](double fc, double gz, double& overlap) {
    Material c = mat(0.3);
    c.cohesion_force = fc;
    c.cohesion_distance = 2e-4;
    Model m;
    m.addMaterial(c);
    const int s = m.addParticle(m.addShape(makeSphere(R)), 0);
    // A ceiling at z = 0 facing down; the sphere hangs below it.
    m.addWall(m.addShape(makePlane()), 0, Vec3::Zero(),
              Quat::FromTwoVectors(Vec3::UnitZ(), -Vec3::UnitZ()));
    m.options.gravity = Vec3(0, 0, gz);
    m.finalize();
    Simulator sim(m);
    sim.setPose(s, Vec3(0, 0, -R), Quat::Identity());
    sim.run(0.3);
    overlap = sim.state().x[s].z() + R;
    return sim.state().x[s].z() > -R - 1e-3;  // still attached
  };
  double ov;
  const double w = mass * g0;
  hang(w, 0.0, ov);                                // no gravity: it rests in the cohesive well
  CHECK(std::abs(ov - w / 5e4) < 0.01 * w / 5e4);  // no load: fc / kn
  CHECK(hang(w / 0.9, -g0, ov));
  CHECK(std::abs(ov - (w / 0.9 - w) / 5e4) < 0.01 * (w / 0.9 - w) / 5e4);
  CHECK_FALSE(hang(w / 1.1, -g0, ov));  // weight above the pull-off force: it falls
  // Damping-free approach and separation through the cohesive zone: no energy gained.
  Material c = mat(0.0, 1.0);
  c.cohesion_force = 0.02;
  c.cohesion_distance = 2e-4;
  Model m;
  m.addMaterial(c);
  const int s = m.addParticle(m.addShape(makeSphere(R)), 0);
  m.addWall(m.addShape(makePlane()), 0, Vec3::Zero());
  m.options.gravity = Vec3::Zero();
  m.finalize();
  Simulator sim(m);
  sim.setPose(s, Vec3(0, 0, R + 1e-3), Quat::Identity());
  sim.setVelocity(s, Vec3(0, 0, -0.5));
  sim.run(0.01);
  const double vout = sim.state().v[s].z();
  const double expect = std::sqrt(0.25);  // the cohesive well is symmetric in and out
  INFO("speed out " << vout);
  CHECK(vout > 0);
  CHECK(std::abs(vout - expect) < 1e-3 * expect);
}

TEST_CASE("e = 1 without friction conserves energy", "[physics]") {
  Model m;
  m.addMaterial(mat(0.0, 1.0));
  const int s = m.addShape(makeSphere(0.01));
  for (int i = 0; i < 30; ++i) m.addParticle(s, 0);
  addPlaneBox(m, 0, 0.04, 0.04);
  m.finalize();
  Simulator sim(m);
  placeOnGrid(sim, 0, 0.04, 0.04, 0.025, 0.001, 3);
  for (int i = 0; i < 30; ++i)
    sim.setVelocity(i, Vec3(0.3 * ((i * 7) % 5 - 2), 0.2 * ((i * 3) % 5 - 2), 0));
  const double kn = m.pairs().get(0, 0).kn;  // (N/m)
  // Kinetic, potential and the elastic energy kn d^2 / 2 stored at each contact point (J).
  auto energy = [&] {
    double e = sim.kineticEnergy() + sim.potentialEnergy();
    for (const ContactPoint& c : sim.contactPoints())
      if (c.depth > 0) e += 0.5 * kn * c.depth * c.depth;
    return e;
  };
  const double e0 = energy();
  double worst = 0, worst_mechanical = 0;
  for (int k = 0; k < 30000; ++k) {
    sim.step();
    worst = std::max(worst, std::abs(energy() - e0));
    worst_mechanical =
        std::max(worst_mechanical, std::abs(sim.kineticEnergy() + sim.potentialEnergy() - e0));
  }
  INFO("largest error of the total energy " << worst << " J, of kinetic + potential alone "
                                            << worst_mechanical << " J, of " << e0 << " J");
  // With the springs' energy counted the total holds at every step (5.5e-5 of it measured,
  // the integrator's O(dt^2) error); without it, up to 10 % sits in the springs.
  CHECK(worst < 2e-4 * e0);
  CHECK(worst < 0.25 * worst_mechanical);
  CHECK(std::abs(energy() - e0) < 1e-3 * e0);
}

TEST_CASE("a run restarted from its snapshot continues bit for bit", "[physics]") {
  // Same-process determinism and the pinned hashes (test_state_hash.cpp) cover repeated
  // runs; this covers restarts: a snapshot is the State written out, and restoring it is an
  // assignment, so 6000 + 6000 steps through a file equal 12000 steps of a landing heap.
  Model m;
  const int first = buildDiceHeap(m, 5);
  m.bodies.resize(first + 40);  // the first 40 dice only: a quick heap
  m.finalize();
  Simulator straight(m);
  placeOnGrid(straight, first, 0.10, 0.10, 0.027, 0.002, 11);
  Simulator halves(m);
  halves.restore(straight.state());
  for (int k = 0; k < 6000; ++k) straight.step(), halves.step();
  const std::string path = std::string(FACET_SCRATCH_DIR) + "/restart.facet";
  std::filesystem::create_directories(FACET_SCRATCH_DIR);
  writeSnapshot(path, halves.model(), halves.state(), SnapshotInfo{});
  SnapshotInfo info;
  Simulator resumed(m);  // a fresh simulator: nothing carried over but the file
  resumed.restore(readSnapshot(path, m, info));
  CHECK(stateHash(resumed.state()) == stateHash(halves.state()));
  REQUIRE(resumed.state().contact_normal.size() == halves.state().contact_normal.size());
  // Files written before 2026-12-24 list their springs in a hash table's order: the same
  // file with its springs reversed reads back to the same state (the table sorted by key).
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  size_t at = 0;
  while (at < lines.size() && lines[at].rfind("springs ", 0) != 0) ++at;
  REQUIRE(at < lines.size());
  const size_t count = std::stoul(lines[at].substr(8));
  REQUIRE(count > 10);
  const auto begin = lines.begin() + static_cast<std::ptrdiff_t>(at + 2);  // after the comment
  std::reverse(begin, begin + static_cast<std::ptrdiff_t>(count));
  const std::string shuffled = std::string(FACET_SCRATCH_DIR) + "/restart_unsorted.facet";
  {
    std::ofstream out(shuffled);
    for (const std::string& l : lines) out << l << "\n";
  }
  const State reread = readSnapshot(shuffled, m, info);
  CHECK(stateHash(reread) == stateHash(halves.state()));
  CHECK(std::is_sorted(reread.history.begin(), reread.history.end(),
                       [](const SpringEntry& x, const SpringEntry& y) { return x.key < y.key; }));
  for (int k = 0; k < 6000; ++k) straight.step(), resumed.step();
  CHECK(straight.contactPoints().size() > 20);
  CHECK(stateHash(resumed.state()) == stateHash(straight.state()));
}
