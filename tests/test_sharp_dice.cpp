// Sharp dice in the simulator under the volume law (contact/volume_law.h, the default
// [method] sharp_law): at rest on each face they stay still; the d6 dropped flat rebounds
// with the study's e; a d4 landing on a vertex rebounds lower than it fell; a pile of mixed
// sharp dice settles with no guard tripping; facet's stability limit accounts for the
// law's stiffness growing with the overlap.
#include <catch2/catch.hpp>
#include <cmath>

#include "bench/scenarios.h"
#include "core/bodies.h"
#include "core/simulator.h"
#include "run/settle.h"

using namespace facet;

namespace {

const DieKind kKinds[] = {DieKind::D4, DieKind::D6, DieKind::D8, DieKind::D10, DieKind::D20};

// One sharp die of `kind` over a floor (and with `box`, four side walls 4 cm away), dt
// chosen as the scenes' "auto" (50 steps per contact, at most half the critical step).
struct OneDie {
  Model m;
  int die = 0, shape = 0;
  explicit OneDie(DieKind kind, int count = 1, double box = 0) {
    const int wall = m.addMaterial(seedWallMaterial(false));
    if (box > 0) {
      addPlaneBox(m, wall, box, box);
    } else {
      m.addWall(m.addShape(makePlane("floor")), wall, Vec3::Zero());
    }
    shape = addSeedDieShape(m, kind, 0.0);
    const int mat = m.addMaterial(seedDiceMaterial(kind));
    for (int k = 0; k < count; ++k) die = m.addParticle(shape, mat);
    die -= count - 1;
    m.options.auto_dt_steps_per_contact = 50;
    m.finalize();
  }
  // The orientation that turns face f of the core straight down.
  Quat faceDown(int f) const {
    return Quat::FromTwoVectors(m.shapes[shape].core.faces()[f].normal, -Vec3::UnitZ());
  }
  // Height of the centre that puts the lowest corner at z.
  double centreAt(const Quat& q, double z) const {
    double low = 1e9;
    for (const Vec3& v : m.shapes[shape].core.verts()) low = std::min(low, (q * v).z());
    return z - low;
  }
};

double angleBetween(const Quat& a, const Quat& b) {
  return 2 * std::acos(std::min(1.0, std::abs(a.dot(b))));
}

}  // namespace

TEST_CASE("sharp dice: at rest on each face, each die stays still", "[sharp]") {
  // Every face of every die, set 1 um into the floor (about its resting overlap). The law's
  // pressure is uniform over the overlap, so a die whose centre of mass is not over its
  // face's centroid (the d10's kites) first tilts until the part of the face still touching
  // is centred under it (up to 3e-3 rad, within 20 um), rocking about that edge until its
  // weak damping (along the normal, at the centre of the touching part) has stopped it: the
  // d10 by about 0.8 s (measured: kinetic energy 7e-9 J at 0.1 s, 4e-13 at 0.6, 2e-15 at
  // 0.8). From 0.8 s on, for 0.2 s, no die moves (0.2 um, its face tilts by under 1e-5 rad)
  // and none keeps kinetic energy to speak of (1e-12 J).
  int cases = 0;
  for (DieKind k : kKinds) {
    OneDie w(k);
    const int faces = static_cast<int>(w.m.shapes[w.shape].core.faces().size());
    for (int f = 0; f < faces; ++f) {
      Simulator sim(w.m);
      const Quat q = w.faceDown(f);
      const Vec3 x0(0.002, -0.001, w.centreAt(q, -1e-6));
      sim.setPose(w.die, x0, q);
      sim.run(0.8);
      const State s1 = sim.state();
      sim.run(0.2);
      const State& s = sim.state();
      INFO(seedDie(k).name << " face " << f << ": moved " << (s1.x[w.die] - x0).transpose()
                           << " m and turned " << angleBetween(s1.q[w.die], q)
                           << " rad by 0.8 s, then " << (s.x[w.die] - s1.x[w.die]).norm()
                           << " m and " << angleBetween(s.q[w.die], s1.q[w.die]) << " rad; kinetic "
                           << sim.kineticEnergy() << " J");
      CHECK((s1.x[w.die] - x0).norm() < 2e-5);
      CHECK(angleBetween(s1.q[w.die], q) < 3e-3);
      // Still: its centre and the face's tilt. A slow turn about the vertical (a few 1e-5
      // rad in 0.2 s, seeded by round-off) is not resisted: one tangential spring cannot
      // resist twist (issue 14's twisting item).
      const Vec3 n = w.m.shapes[w.shape].core.faces()[f].normal;
      const Vec3 n1 = s1.q[w.die] * n, n2 = s.q[w.die] * n;
      CHECK((s.x[w.die] - s1.x[w.die]).norm() < 2e-7);
      CHECK(std::acos(std::min(1.0, n1.dot(n2))) < 1e-5);
      CHECK(sim.kineticEnergy() < 1e-12);
      ++cases;
    }
  }
  CHECK(cases == 4 + 6 + 8 + 10 + 20);
}

TEST_CASE("sharp dice: a d6 dropped flat rebounds with the study's e", "[sharp]") {
  // From 0.5 m, as the study measured e = 0.54 (seeds.md): flat on a face the volume law is
  // the study's linear spring, so the restitution that sets its damping comes back (2 %).
  OneDie w(DieKind::D6);
  Simulator sim(w.m);
  const Quat q = w.faceDown(0);
  const double z0 = w.centreAt(q, 0.5);
  sim.setPose(w.die, Vec3(0, 0, z0), q);
  const double rest = w.centreAt(q, 0);
  bool hit = false, rising = false;
  double apex = 0;
  for (int k = 0; k < 200000 && !(rising && sim.state().v[w.die].z() < 0); ++k) {
    sim.step();
    hit = hit || sim.state().x[w.die].z() < rest;
    rising = rising || (hit && sim.state().v[w.die].z() > 0);
    if (rising) apex = std::max(apex, sim.state().x[w.die].z());
  }
  const double e = std::sqrt((apex - rest) / (z0 - rest));
  INFO("rebound " << apex - rest << " m of 0.5 m: e = " << e);
  CHECK(e == Approx(0.54).epsilon(0.02));
}

TEST_CASE("sharp dice: a d4 landing on a vertex rebounds lower than it fell", "[sharp]") {
  // Corner first from 5 cm: it sinks into the floor, as the volume law's vertices do, bounces
  // (leaves the floor) and rises less than it fell; no guard trips.
  OneDie w(DieKind::D4);
  const ConvexPolyhedron& core = w.m.shapes[w.shape].core;
  const Quat q = Quat::FromTwoVectors(core.verts()[0].normalized(), -Vec3::UnitZ());
  Simulator sim(w.m);
  const double z0 = w.centreAt(q, 0.05);
  sim.setPose(w.die, Vec3(0, 0, z0), q);
  double low = 1e9, apex = -1e9;
  bool hit = false, left = false;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    const double z = sim.state().x[w.die].z();
    const bool touching = !sim.contactPairs().empty();
    hit = hit || touching;
    left = left || (hit && !touching);
    low = std::min(low, z);
    if (left) apex = std::max(apex, z);
    if (left && sim.state().v[w.die].z() < 0) break;
  }
  const double rest = w.centreAt(q, 0);
  INFO("fell " << z0 - rest << " m to a vertex, sank " << rest - low << " m, rose to "
               << apex - rest << " m");
  CHECK(left);
  CHECK(apex < z0);
  CHECK(apex > low);
}

TEST_CASE("sharp dice: a pile of 60 mixed dice settles with no guard tripping", "[sharp]") {
  // Twelve of each kind on a grid 2.6 cm apart, four a layer, 15 layers (up to 0.4 m), in an
  // 8 x 8 cm box, random orientations, left to fall and settle: at rest (1e-6 J per die)
  // within 2 s, and every guard quiet (the overlap guard, the energy budget).
  Model m;
  const int wall = m.addMaterial(seedWallMaterial(false));
  addPlaneBox(m, wall, 0.04, 0.04);
  int first = -1;
  for (int n = 0; n < 60; ++n) {
    const DieKind k = kKinds[n % 5];
    const int id = m.addParticle(addSeedDieShape(m, k, 0.0), m.addMaterial(seedDiceMaterial(k)));
    if (first < 0) first = id;
  }
  m.options.auto_dt_steps_per_contact = 50;
  m.finalize();
  Simulator sim(m);
  placeOnGrid(sim, first, 0.035, 0.035, 0.026, 0.02, 5);
  std::vector<int> dice;
  for (int n = 0; n < 60; ++n) dice.push_back(first + n);
  SettleCriteria c;
  c.ke_per_particle = 1e-6;
  c.min_time = 0.2;
  c.max_time = 2.0;
  SettleResult r;
  REQUIRE_NOTHROW(r = settle(sim, dice, c, [](double) {}));
  INFO("kinetic energy " << r.ke_per_particle << " J per die at t = " << sim.state().time << " s");
  CHECK(r.at_rest);
  for (int i : dice) {  // in the box, none thrown out or through a wall
    CHECK(sim.state().x[i].z() > 0);
    CHECK(sim.state().x[i].z() < 0.15);
    CHECK(sim.state().x[i].head<2>().cwiseAbs().maxCoeff() < 0.04);
  }
}

TEST_CASE("sharp dice: the stability limit counts the volume law's growing stiffness", "[sharp]") {
  // Two d6 (the limit comes from die against die): the overlap's vector area reaches at most
  // half the cube's surface, 3 faces, so the stiffness reaches 9 kn in one wrench, where
  // the points of a face-face patch are at most 4 + 4 - 1 = 7 springs of kn.
  OneDie sharp(DieKind::D6);
  Model lin;
  const int wall = lin.addMaterial(seedWallMaterial(false));
  lin.addWall(lin.addShape(makePlane("floor")), wall, Vec3::Zero());
  const int s = addSeedDieShape(lin, DieKind::D6, 0.0);
  lin.addParticle(s, lin.addMaterial(seedDiceMaterial(DieKind::D6)));
  lin.options.sharp_law = SharpLaw::Points;
  lin.finalize();
  // Both with the tangential spring kt = kn on the same effective mass m* (each die loaded at
  // its bounding radius rho) and the twisting spring kt rho^2 (2 / I_min): in units of kn / m*,
  // t = 2 rho^2 m* / I_min.
  const Body& die = sharp.m.bodies[sharp.die];
  const double rho = sharp.m.shapes[sharp.shape].bounding_radius, imin = die.inertia.minCoeff();
  const double meff = 1 / (2 * (1 / die.mass + rho * rho / imin));
  const double t = 2 * rho * rho * meff / imin;
  INFO(lin.stability().limiting << "\n" << sharp.m.stability().limiting);
  CHECK(sharp.m.stability().dt_critical / lin.stability().dt_critical ==
        Approx(std::sqrt((7.0 + 1 + t) / (9.0 + 1 + t))).epsilon(1e-9));
  CHECK(sharp.m.stability().limiting.find("volume law") != std::string::npos);
}
