// Rigid rotation: the torque-free asymmetric top and the intermediate-axis flip.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/simulator.h"
#include "integrate/integrator.h"

using namespace facet;

namespace {

// A free brick (2 x 3 x 5 cm, steel-like density) with no gravity and no walls.
struct FreeBrick {
  Model model;
  int body = 0;
  FreeBrick(double dt) {
    Material m;
    m.name = "steel";
    m.density = 7800;
    model.addMaterial(m);
    const int s = model.addShape(makeBox(Vec3(0.025, 0.015, 0.01), "brick"));
    model.shapes[s] = makePolyhedron(model.shapes[s].core, 0.0, "brick");
    body = model.addParticle(s, 0);
    model.options.gravity = Vec3::Zero();
    model.options.dt = dt;
    model.finalize();
  }
};

// Euler's equations for body-frame angular momentum, RK4: dLb/dt = Lb x (Lb / I).
Vec3 eulerRK4(Vec3 Lb, const Vec3& I, double h) {
  auto f = [&](const Vec3& l) { return Vec3(l.cross(l.cwiseQuotient(I))); };
  const Vec3 k1 = f(Lb), k2 = f(Lb + 0.5 * h * k1), k3 = f(Lb + 0.5 * h * k2), k4 = f(Lb + h * k3);
  return Lb + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

}  // namespace

TEST_CASE("torque-free asymmetric top conserves L exactly and energy without drift",
          "[integrator]") {
  // Drift per 1e5 steps, measured at each step size: |dL|/|L| stays at round-off (< 1e-12);
  // energy error is bounded and shrinks as dt^2 (the splitting is symplectic), no drift.
  double prev_err = 0;
  for (double dt : {2e-4, 1e-4}) {
    FreeBrick b(dt);
    Simulator sim(b.model);
    sim.setAngularVelocity(b.body, Vec3(3.0, 40.0, 7.0));  // rad/s
    const Vec3 L0 = sim.state().L[b.body];
    const double E0 = sim.kineticEnergy();
    double maxErr = 0, errFirstHalf = 0, errSecondHalf = 0;
    for (int k = 0; k < 100000; ++k) {
      sim.step();
      const double err = std::abs(sim.kineticEnergy() - E0) / E0;
      maxErr = std::max(maxErr, err);
      double& half = k < 50000 ? errFirstHalf : errSecondHalf;
      half = std::max(half, err);
    }
    const Vec3 L1 = sim.state().L[b.body];
    INFO("dt " << dt << ": max |dE|/E " << maxErr << ", |dL|/|L| " << (L1 - L0).norm() / L0.norm());
    CHECK((L1 - L0).norm() / L0.norm() < 1e-12);
    // Recompute L from the final orientation and body-frame momentum: consistent state.
    const Vec3 w = sim.state().w[b.body];
    const Mat3 R = sim.state().q[b.body].toRotationMatrix();
    const Vec3 Lw = R * b.model.bodies[b.body].inertia.asDiagonal() * R.transpose() * w;
    CHECK((Lw - L0).norm() / L0.norm() < 1e-10);
    CHECK(maxErr < 2e-6);  // 7.8e-7 measured at the largest dt
    // No drift: the second half of the run is no worse than the first (bounded oscillation).
    CHECK(errSecondHalf < 1.5 * errFirstHalf);
    if (prev_err > 0) CHECK(maxErr < 0.35 * prev_err);  // second order: halving dt cuts it by ~4
    prev_err = maxErr;
  }
}

TEST_CASE("a body spun near its intermediate axis flips when Euler's equations say",
          "[integrator]") {
  FreeBrick b(5e-5);
  const Vec3 I = b.model.bodies[b.body].inertia;  // ascending: axis 1 is intermediate
  REQUIRE(I[0] < I[1]);
  REQUIRE(I[1] < I[2]);
  Simulator sim(b.model);
  const Vec3 w0(0.01, 20.0, 0.01);  // body frame = world frame at start (q = identity)
  sim.setAngularVelocity(b.body, w0);
  // Reference: first time the intermediate-axis component of L changes sign (RK4, tiny step).
  Vec3 Lb = I.cwiseProduct(w0);
  double t_ref = -1;
  for (double t = 0; t < 10; t += 1e-6) {
    const Vec3 next = eulerRK4(Lb, I, 1e-6);
    if (Lb[1] > 0 && next[1] <= 0) {
      t_ref = t + 1e-6 * Lb[1] / (Lb[1] - next[1]);
      break;
    }
    Lb = next;
  }
  REQUIRE(t_ref > 0);
  double t_sim = -1, prev = 1;
  for (int k = 0; k < 400000 && t_sim < 0; ++k) {
    sim.step();
    const Vec3 lb = sim.state().q[b.body].conjugate() * sim.state().L[b.body];
    if (prev > 0 && lb[1] <= 0) t_sim = sim.state().time;
    prev = lb[1];
  }
  INFO("flip at " << t_sim << " s, Euler reference " << t_ref << " s");
  REQUIRE(t_sim > 0);
  CHECK(std::abs(t_sim - t_ref) < 0.01 * t_ref);
}

TEST_CASE("spin about the major and minor axes is stable", "[integrator]") {
  for (int axis : {0, 2}) {
    FreeBrick b(1e-4);
    Simulator sim(b.model);
    Vec3 w(0.2, 0.2, 0.2);
    w[axis] = 20;
    sim.setAngularVelocity(b.body, w);
    double minAlign = 1;
    for (int k = 0; k < 50000; ++k) {
      sim.step();
      const Vec3 lb = sim.state().q[b.body].conjugate() * sim.state().L[b.body];
      minAlign = std::min(minAlign, lb[axis] / lb.norm());
    }
    CHECK(minAlign > 0.99);
  }
}

TEST_CASE("2D mode moves in x-z and rotates about y only", "[integrator]") {
  FreeBrick b(1e-4);
  b.model.options.two_d = true;
  Simulator sim(b.model);
  sim.setVelocity(b.body, Vec3(1, 1, 1));
  sim.setAngularVelocity(b.body, Vec3(3, 5, 7));
  for (int k = 0; k < 1000; ++k) sim.step();
  CHECK(sim.state().x[b.body].y() == 0);
  const Vec3 axis = Eigen::AngleAxisd(sim.state().q[b.body]).axis();
  CHECK(std::abs(std::abs(axis.y()) - 1) < 1e-12);
}
