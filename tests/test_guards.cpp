// Stability guards: the time-step limit, the steps-per-contact warning, blow-up detection.
#include <catch2/catch.hpp>

#include "bench/scenarios.h"
#include "core/simulator.h"

using namespace facet;
using Catch::Matchers::Contains;

namespace {

Model spheres(double dt, int n = 20) {
  Model m;
  m.addMaterial(seedSphereMaterial());
  const int s = m.addShape(makeSphere(0.01));
  for (int i = 0; i < n; ++i) m.addParticle(s, 0);
  addPlaneBox(m, 0, 0.05, 0.05);
  m.options.dt = dt;
  return m;
}

}  // namespace

TEST_CASE("a time step above the stability limit is refused with the numbers", "[guards]") {
  Model m = spheres(1e-5);
  m.finalize();
  const double dtc = m.stability().dt_critical;
  // Sphere on sphere, the stiffest: w^2 <= kn / (m/2) + kt / (m / 7) (a tangential load
  // also spins each sphere: 1/m + R^2 / I = 3.5 / m per sphere).
  const double mass = m.bodies[0].mass;
  const double zeta = m.pairs().get(0, 0).zeta;
  const double expect =
      2 / std::sqrt(2 * 5e4 / mass + 7 * 5e4 / mass) * (std::sqrt(1 + zeta * zeta) - zeta);
  CHECK(std::abs(dtc - expect) < 1e-9 * expect);
  Model bad = spheres(1.01 * dtc);
  REQUIRE_THROWS_WITH(bad.finalize(),
                      Contains("exceeds the stability limit") && Contains("kn = 50000 N/m"));
}

TEST_CASE("a polyhedron's critical step uses its contacts far from the centre of mass",
          "[guards]") {
  Model m;
  m.addMaterial(seedDiceMaterial(DieKind::D4));
  m.addParticle(addSeedDieShape(m, DieKind::D4), 0);
  m.addWall(m.addShape(makePlane()), 0, Vec3::Zero());
  m.finalize();
  const Body& b = m.bodies[0];
  const double rho = m.shapes[0].bounding_radius;
  const double meff = 1 / (1 / b.mass + rho * rho / b.inertia.minCoeff());
  CHECK(meff < 0.3 * b.mass);  // a tetrahedron's corner is much lighter than its mass
  const double zeta = m.pairs().get(0, 0).zeta;
  // The stiffest pair is d4 on d4: up to 3 + 3 - 1 corners, each body loaded at its corner,
  // and the patch's twisting spring kt <r^2> with <r^2> at most rho^2 on both inertias.
  const double twist = 5e4 * rho * rho * 2 / b.inertia.minCoeff();
  const double expect = 2 / std::sqrt(5 * 5e4 * 2 / meff + 5e4 * 2 / meff + twist) *
                        (std::sqrt(1 + zeta * zeta) - zeta);
  CHECK(std::abs(m.stability().dt_critical - expect) < 1e-9 * expect);
}

TEST_CASE("fewer than 20 steps per contact gives a warning", "[guards]") {
  Model m = spheres(1e-5);
  m.finalize();
  CHECK(m.stability().warnings.empty());
  Model coarse = spheres(m.stability().contact_time / 15);
  coarse.finalize();
  REQUIRE(coarse.stability().warnings.size() == 1);
  CHECK_THAT(coarse.stability().warnings[0], Contains("steps per contact"));
}

TEST_CASE("a blow-up stops the run and names the body and the time", "[guards]") {
  Model m = spheres(1e-5);
  m.finalize();
  m.options.dt = 3 * m.stability().dt_critical;  // past the limit, behind the guard's back
  Simulator sim(m);
  placeOnGrid(sim, 0, 0.05, 0.05, 0.021, 0.0, 1);
  REQUIRE_THROWS_WITH(sim.run(1.0), Contains("blow-up at t =") && Contains("body"));
}

TEST_CASE("an impact too fast for the stiffness stops on the overlap guard", "[guards]") {
  Model m = spheres(1e-5, 1);
  m.options.gravity = Vec3::Zero();
  m.finalize();
  Simulator sim(m);
  sim.setPose(0, Vec3(0, 0, 0.0102), Quat::Identity());
  sim.setVelocity(0, Vec3(0, 0, -30));  // peak overlap v sqrt(m/k) = 1 cm: half the sphere
  REQUIRE_THROWS_WITH(sim.run(0.01), Contains("overlap") && Contains("exceeds the limit"));
  // The same impact at 1 m/s is fine.
  Simulator ok(m);
  ok.setPose(0, Vec3(0, 0, 0.0102), Quat::Identity());
  ok.setVelocity(0, Vec3(0, 0, -1));
  REQUIRE_NOTHROW(ok.run(0.01));
}
