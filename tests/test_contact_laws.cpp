// Binary impacts against the closed forms of the clamped spring-dashpot (and Hertz).
#include <catch2/catch.hpp>
#include <cmath>

#include "bench/scenarios.h"
#include "contact/laws.h"
#include "contact/materials.h"
#include "contact/restitution.h"
#include "core/simulator.h"

using namespace facet;

namespace {

struct Impact {
  double e, duration, peak;
};

// Sphere (R = 1 cm, 1340 kg/m^3) against a sphere or a floor plane at v0, no gravity.
Impact impact(const Material& mat, bool wall, double v0, double dt) {
  Model m;
  m.addMaterial(mat);
  const int s = m.addShape(makeSphere(0.01));
  const int a = m.addParticle(s, 0);
  int b = -1;
  if (wall)
    b = m.addWall(m.addShape(makePlane()), 0, Vec3::Zero());
  else
    b = m.addParticle(s, 0);
  m.options.gravity = Vec3::Zero();
  m.options.dt = dt;
  m.finalize(v0);
  Simulator sim(m);
  sim.setPose(a, Vec3(0, 0, 0.0105), Quat::Identity());
  sim.setVelocity(a, Vec3(0, 0, -v0));
  if (!wall) {
    sim.setPose(b, Vec3(0, 0, -0.0105), Quat::Identity());
    sim.setVelocity(b, Vec3(0, 0, v0));
  }
  const double vrel0 = wall ? v0 : 2 * v0;
  Impact r{0, 0, 0};
  bool started = false;
  for (int k = 0; k < 2000000; ++k) {
    sim.step();
    const double gap =
        wall ? sim.state().x[a].z() - 0.01 : sim.state().x[a].z() - sim.state().x[b].z() - 0.02;
    r.peak = std::max(r.peak, -gap);
    const bool force = sim.contactForce(a).norm() > 0;
    if (force) started = true, r.duration += dt;
    if (started && gap > 0.0005) break;
  }
  const double vrel1 = wall ? sim.state().v[a].z() : sim.state().v[a].z() - sim.state().v[b].z();
  r.e = vrel1 / vrel0;
  return r;
}

// The seed's gum-ball spheres (1340 kg/m^3, kn = 5e4 N/m) with restitution e, no friction.
Material linearMaterial(double e) {
  Material m = seedSphereMaterial();
  m.restitution = e;
  m.friction = 0;
  m.rolling = 0;
  return m;
}

}  // namespace

TEST_CASE("clamped linear law: e(zeta) closed form matches a fine ODE integration", "[contact]") {
  for (double zeta : {0.05, 0.3, 0.7, 0.95, 1.0, 1.3, 2.0}) {
    // m = k = 1: x'' = -max(0, x + 2 zeta x'), x(0) = 0, x'(0) = 1, until the force ends.
    double x = 0, v = 1;
    const double h = 1e-6;
    for (int i = 0; i < 100000000; ++i) {
      auto acc = [&](double xx, double vv) { return -std::max(0.0, xx + 2 * zeta * vv); };
      const double k1x = v, k1v = acc(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      if (v < 0 && x + 2 * zeta * v <= 0) break;
    }
    INFO("zeta " << zeta);
    CHECK(std::abs(-v - linearRestitution(zeta)) < 1e-5);
  }
  for (double e : {0.1, 0.135, 0.3, 0.54, 0.9, 0.99})
    CHECK(std::abs(linearRestitution(linearDampingRatio(e)) - e) < 1e-12);
}

TEST_CASE(
    "binary impact returns the requested e within 0.5 %, with the closed-form duration and peak "
    "overlap",
    "[contact]") {
  // Tolerances: e 0.5 %, peak overlap 0.5 %, force duration 1 % + 2 dt, at 100 and 400 steps
  // per contact; at 25 steps per contact e stays within 2 %.
  for (bool wall : {false, true}) {
    for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 0.95}) {
      const Material mat = linearMaterial(e);
      const double mass = 1340 * 4.0 / 3.0 * kPi * 1e-6;
      const double mstar = wall ? mass : mass / 2;
      const double zeta = linearDampingRatio(e);
      const double tc = linearContactTime(zeta, 5e4, mstar);
      const double v0 = 0.5;
      const double peak = linearPeakOverlap(zeta, 5e4, mstar, v0 * (wall ? 1 : 2));
      for (double spc : {25.0, 100.0, 400.0}) {
        const double dt = tc / spc;
        const Impact r = impact(mat, wall, v0, dt);
        INFO((wall ? "sphere-wall" : "sphere-sphere")
             << " e " << e << " steps/contact " << spc << ": e " << r.e << " duration "
             << r.duration << " (" << tc << ") peak " << r.peak << " (" << peak << ")");
        if (spc < 50) {
          CHECK(std::abs(r.e - e) < 0.02 * e);
          continue;
        }
        CHECK(std::abs(r.e - e) < 0.005 * e);
        CHECK(std::abs(r.peak - peak) < 0.005 * peak);
        CHECK(std::abs(r.duration - tc) < 0.01 * tc + 2 * dt);
      }
    }
  }
}

TEST_CASE("Hertz impact: e from restitution, duration and peak overlap of Hertz theory",
          "[contact]") {
  Material mat;
  mat.name = "h";
  mat.density = 1300;
  mat.youngs = 2e8;
  mat.poisson = 0.35;
  mat.friction = 0;
  const double R = 0.01, mass = 1300 * 4.0 / 3.0 * kPi * R * R * R, v0 = 0.5;
  const double Eeff = 1 / (2 * (1 - 0.35 * 0.35) / 2e8);
  const double Rs = R / 2, ms = mass / 2, vr = 2 * v0;
  // Undamped closed forms (Hertz): peak (15 m* v^2 / (16 E* sqrt R*))^(2/5), duration 2.868
  // (m*^2/(R* E*^2 v))^(1/5).
  mat.restitution = 1.0;
  {
    const double tc = 2.868 * std::pow(ms * ms / (Rs * Eeff * Eeff * vr), 0.2);
    const Impact r = impact(mat, false, v0, tc / 400);
    const double peak = std::pow(15 * ms * vr * vr / (16 * Eeff * std::sqrt(Rs)), 0.4);
    INFO("e " << r.e << " duration " << r.duration << " vs " << tc << ", peak " << r.peak << " vs "
              << peak);
    CHECK(std::abs(r.e - 1) < 1e-3);
    CHECK(std::abs(r.peak - peak) < 0.005 * peak);
    CHECK(std::abs(r.duration - tc) < 0.01 * tc);
  }
  for (double e : {0.2, 0.5, 0.8}) {
    mat.restitution = e;
    const double tc = 2.868 * std::pow(ms * ms / (Rs * Eeff * Eeff * vr), 0.2);
    for (double speed : {0.5, 2.0}) {  // Tsuji-type damping: e does not depend on speed
      const Impact r = impact(mat, false, speed, tc / 400);
      INFO("Hertz e " << e << " at " << speed << " m/s: " << r.e);
      CHECK(std::abs(r.e - e) < 0.005 * e);
    }
  }
}

TEST_CASE("Hertz rolling spring: stiffness from the normal law's tangent stiffness, torque capped",
          "[contact][rolling]") {
  // Ai et al.'s spring kr = 2.25 kn mu_r^2 R*^2 needs a stiffness in N/m: under Hertz, the
  // derivative of the normal force at the current depth, here taken by a central difference
  // of normalForce itself. (The rolling law once took Hertz's prefactor 4/3 E* sqrt(R*), in
  // N/m^1.5, which at these depths is 70 to 2100 times too stiff.)
  Material mat;
  mat.youngs = 2 * 1e7 * (1 + 0.35);  // the cone scene's cheapest shear modulus, 1e7 Pa
  mat.poisson = 0.35;
  mat.restitution = 0.5;
  mat.rolling = 0.2;
  const PairTable table({mat}, {});
  const PairParams& p = table.get(0, 0);
  REQUIRE(p.law == NormalLaw::Hertz);
  const double r_eff = 0.002, mu_r = 0.2;
  const Vec3 n(0, 0, 1);
  for (double depth : {1e-7, 1e-6, 1e-5, 1e-4}) {
    const double h = depth * 1e-4;
    const double fplus = normalForce(p, depth + h, 0, 1, r_eff, 1, 1).repulsive;
    const double fminus = normalForce(p, depth - h, 0, 1, r_eff, 1, 1).repulsive;
    const double kn = (fplus - fminus) / (2 * h);
    const double f_rep = normalForce(p, depth, 0, 1, r_eff, 1, 1).repulsive;
    const double kr = 2.25 * kn * mu_r * mu_r * r_eff * r_eff;
    // A rotation of a hundredth of the one that reaches the cap: the spring's own torque.
    const double dt = 1e-6;
    const double theta = 0.01 * mu_r * r_eff * f_rep / kr;
    Vec3 spring = Vec3::Zero();
    const Vec3 M = rollingTorque(p, f_rep, n, Vec3(theta / dt, 0, 0), dt, depth, r_eff, spring);
    INFO("depth " << depth << " m");
    CHECK(M.x() == Approx(-kr * theta).epsilon(1e-6));
    CHECK(std::abs(M.y()) + std::abs(M.z()) == 0);
    // A thousand times further: held at mu_r R* F_n.
    spring = Vec3::Zero();
    const Vec3 Mcap =
        rollingTorque(p, f_rep, n, Vec3(1000 * theta / dt, 0, 0), dt, depth, r_eff, spring);
    CHECK(Mcap.norm() == Approx(mu_r * r_eff * f_rep).epsilon(1e-12));
  }
}
