// The discharge on the experiment's clock: a particle counts when its centre crosses the
// orifice plane going down, not when it is removed exit_depth below (result.h, CurvePoint).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "run/discharge_counter.h"
#include "run/runner.h"

using namespace facet;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Spheres of 1 cm in a one-layer slice hopper, 30 degrees, orifice 4 cm.
std::string scene(const std::string& particles, const std::string& stages) {
  return "[scene]\nname = \"clock\"\nseed = 5\nstages = " + stages +
         "\n[[material]]\nname = \"ball\"\ndensity = 1000\nkn = 1e4\nrestitution = 0.5\n"
         "friction = 0.3\n[[particles]]\nname = \"ball\"\nshape = \"sphere\"\ndiameter = 0.01\n"
         "material = \"ball\"\n" +
         particles +
         "\n[hopper]\nwidth = 0.1\nheight = 0.25\ngap = 0.012\nhalf_angle = 30\norifice = 0.04\n"
         "material = \"ball\"\n[fill]\nrate = 2000\n[settle]\nke_per_particle = 1e-7\n"
         "max_time = 1.0\n[discharge]\nmax_time = 3.0\nblocked_after = 0.3\n";
}

RunResult run(const std::string& name, const std::string& text) {
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/clock";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name + ".toml";
  std::ofstream(path) << text;
  const Scene sc = loadScene(path);
  BuiltScene b;
  buildScene(sc, b);
  return runScene(sc, b, RunOptions{});
}

}  // namespace

TEST_CASE(
    "discharge clock: a sphere dropped through the open orifice crosses it at the "
    "free-fall time",
    "[discharge]") {
  // Released at rest 5 cm above the orifice plane as the gate opens: its centre crosses
  // z = 0 at sqrt(2 h / g), and is removed exit_depth (5 cm) plus its radius lower.
  const double h = 0.05, g = 9.81;
  const RunResult r =
      run("drop", scene("count = 1\npositions = [[0, 0, 0.05]]", "[\"open\", \"discharge\"]"));
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::Complete);
  const double fall = std::sqrt(2 * h / g);
  // Symplectic Euler gains up to one step on the exact fall; the crossing is interpolated.
  CHECK_THAT(r.first_through, WithinAbs(fall, 2 * r.dt));
  // On the curve: nothing past before the crossing, the one sphere after it; it is removed
  // (the "discharged" column) only when it has fallen sqrt(2 (h + 0.055) / g).
  const double removed = std::sqrt(2 * (h + 0.05 + 0.005) / g);
  for (const CurvePoint& p : r.curve) {
    if (p.t < fall - 2 * r.dt) CHECK(p.passed == 0);
    if (p.t > fall + 2 * r.dt) CHECK(p.passed == 1);
    if (p.t < removed - 2 * r.dt) CHECK(p.particles == 0);
    CHECK(p.passed >= p.particles);
  }
  CHECK(r.curve.back().passed_fraction == 1.0);
}

TEST_CASE(
    "discharge clock: the flow rate is the same on both clocks, and the orifice's "
    "curve leads",
    "[discharge]") {
  const RunResult r =
      run("flow", scene("count = 80", "[\"fill\", \"settle\", \"open\", \"discharge\"]"));
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::Complete);
  REQUIRE(r.discharged == 80);
  // The same particles, each counted about one fall time (0.1 s) earlier: the 20-80 % slope
  // does not change beyond the noise of 48 particles.
  CHECK_THAT(r.flow_rate_passed, WithinRel(r.flow_rate_mass, 0.08));
  CHECK(r.first_through > 0);
  CHECK(r.first_through < 0.1);  // the bottom layer starts falling as the gate goes
  CHECK(r.steady_after >= r.first_through);
  double lead = 0;
  for (const CurvePoint& p : r.curve) {
    CHECK(p.passed >= p.particles);
    lead = std::max(lead, p.passed_fraction - p.fraction);
  }
  CHECK(lead > 0.1);  // the old curve lagged by a tenth of a second of flow
  CHECK(r.curve.back().passed == 80);
  CHECK(r.curve.back().resting_mass == 0);  // nothing left to rest
}

TEST_CASE("discharge: the pile-up left on a flat bottom is the mass not discharged, at rest",
          "[discharge]") {
  std::string text = scene("count = 80", "[\"fill\", \"settle\", \"open\", \"discharge\"]");
  text.replace(text.find("half_angle = 30"), 15, "half_angle = 90");
  const RunResult r = run("flat", text);
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::Stopped);  // heaps beside the orifice, none over it
  const CurvePoint& end = r.curve.back();
  const double left = r.total_mass - r.discharged_mass;
  REQUIRE(left > 0);
  // The flow stopped 0.3 s before: everything left rests; the spheres (1 cm, no rolling
  // resistance) leave heaps one layer high, all within 1.5 d of the floor.
  CHECK_THAT(end.resting_mass, WithinRel(left, 1e-12));
  CHECK_THAT(end.wall_layer_resting_mass, WithinRel(left, 1e-12));
  // While it flowed, most of what was still in the hopper moved.
  double least = 1;
  for (const CurvePoint& p : r.curve)
    if (p.fraction < 0.5) least = std::min(least, p.resting_mass / (r.total_mass - p.mass));
  CHECK(least < 0.5);
}

TEST_CASE("sliding gate: a particle resting on it drops when the gate's edge passes under it",
          "[discharge]") {
  // A frictionless sphere (r = 5 mm) rests on the gate 1 cm right of the orifice's centre.
  // The gate (orifice 4 cm, walls 1 cm) spans x = -3..3 cm and slides +x at 0.5 m/s from
  // t = 0.1 s: its trailing edge passes under the sphere at 0.1 + 0.04 / 0.5 = 0.18 s.
  std::string text =
      scene("count = 1\npositions = [[0.01, 0, 0.00502]]", "[\"open\", \"discharge\"]") +
      "[open]\ndelay = 0.1\ngate = \"slide\"\nspeed = 0.5\ndirection = \"x\"\n";
  text.replace(text.find("friction = 0.3"), 14, "friction = 0.0");
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/clock";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/gate.toml";
  std::ofstream(path) << text;
  const Scene sc = loadScene(path);
  BuiltScene b;
  buildScene(sc, b);
  double zRest = 0, zBefore = 0, zAfter = 0, xBefore = 0;
  const int p = b.particles[0];
  Probe probe(1e-3, [&](const Model&, const State& st) {
    if (std::abs(st.time - 0.09) < 5e-4) zRest = st.x[p].z();
    if (std::abs(st.time - 0.175) < 5e-4) zBefore = st.x[p].z(), xBefore = st.x[p].x();
    if (std::abs(st.time - 0.21) < 5e-4) zAfter = st.x[p].z();
  });
  RunOptions o;
  o.observers.push_back(&probe);
  const RunResult r = runScene(sc, b, o);
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::Complete);
  CHECK_THAT(r.open_time, WithinAbs(0.1, 2 * r.dt));
  CHECK(zRest > 0.0049);                        // resting on the gate (overlap m g / kn)
  CHECK_THAT(zBefore, WithinAbs(zRest, 1e-5));  // still held 5 ms before the edge passes
  CHECK_THAT(xBefore, WithinAbs(0.01, 1e-6));   // frictionless: not dragged
  CHECK(zAfter < zRest - 0.002);                // 30 ms after, falling through
  // It crosses the orifice plane about when it lost its support plus the fall of its
  // radius: well after 0.18 s, well before an instant opening would have it (0.1 + 0.03 s).
  CHECK(r.first_through > 0.08);
  CHECK(r.first_through < 0.08 + 0.06);
}

TEST_CASE("an arch bridges the orifice from edge to edge; a sphere perched on its edge does not",
          "[discharge]") {
  // The tiny hopper with a flat bottom and a 4 cm orifice, 20 spheres of 1 cm; no particle
  // leaves for longer than blocked_after. Five spheres in a row across the opening (each
  // touching the next) block it; one sphere perched over an edge, its centre 2 mm inside
  // the opening, and the rest beside it is a flow that stopped, not an arch.
  const Scene sc = loadScene(std::string(FACET_SOURCE_DIR) + "/tests/data/ensemble_hopper.toml",
                             {"hopper.half_angle=90", "hopper.orifice=0.04"});
  BuiltScene b;
  buildScene(sc, b);
  auto verdict = [&](const std::vector<Vec3>& at) {
    std::vector<Vec3> x(b.model.bodies.size(), Vec3(0, 0, -1e4));
    for (size_t k = 0; k < b.particles.size(); ++k)
      x[b.particles[k]] = k < at.size() ? at[k] : Vec3(0.03 + 0.0005 * k, 0, 0.005 + 0.01 * k);
    DischargeCounter c(sc, b, 0, 0);
    auto active = [](int) { return true; };
    auto remove = [](int) {};
    c.update(0, x, active, remove);
    return c.update(sc.discharge.blocked_after + 0.01, x, active, remove);
  };
  using V = DischargeCounter::Verdict;
  CHECK(verdict({{-0.02, 0, 0.005},
                 {-0.01, 0, 0.006},
                 {0, 0, 0.007},
                 {0.01, 0, 0.006},
                 {0.02, 0, 0.005}}) == V::Blocked);
  CHECK(verdict({{-0.018, 0, 0.004}}) == V::Stopped);
  // A gap in the chain (the middle sphere missing) bridges nothing either.
  CHECK(verdict({{-0.02, 0, 0.005}, {-0.01, 0, 0.006}, {0.01, 0, 0.006}, {0.02, 0, 0.005}}) ==
        V::Stopped);
  // One sphere larger than the opening over it (a 1 cm sphere on a 0.8 cm orifice) blocks.
  const Scene narrow = loadScene(std::string(FACET_SOURCE_DIR) + "/tests/data/ensemble_hopper.toml",
                                 {"hopper.half_angle=90", "hopper.orifice=0.008"});
  BuiltScene nb;
  buildScene(narrow, nb);
  std::vector<Vec3> x(nb.model.bodies.size(), Vec3(0, 0, -1e4));
  for (size_t k = 0; k < nb.particles.size(); ++k)
    x[nb.particles[k]] = k == 0 ? Vec3(0.001, 0, 0.003) : Vec3(0.03, 0, 0.005 + 0.01 * k);
  DischargeCounter c(narrow, nb, 0, 0);
  c.update(
      0, x, [](int) { return true; }, [](int) {});
  CHECK(c.update(
            narrow.discharge.blocked_after + 0.01, x, [](int) { return true; }, [](int) {}) ==
        V::Blocked);
}

TEST_CASE(
    "discharge clock: a particle held under a wall's end does not hold the clock; a "
    "falling one does",
    "[discharge]") {
  // The tiny flat-bottomed hopper, 4 cm orifice: the rest of the spheres beside it, and one
  // sphere (d = 1 cm) just below the orifice plane at the edge of the opening, as a cohesive
  // particle stuck under the end of a wall. It jitters: 0.02 m/s up and down by turns (past
  // the 5 % of sqrt(g d) = 0.016 m/s that counts as falling) about z = -4 mm, going nowhere.
  // The flow has stopped: after blocked_after the verdict is Stopped. The same sphere falling
  // at that speed (0.2 mm a 0.01 s update) is on its way out: the clock waits for it.
  const Scene sc = loadScene(std::string(FACET_SOURCE_DIR) + "/tests/data/ensemble_hopper.toml",
                             {"hopper.half_angle=90", "hopper.orifice=0.04"});
  BuiltScene b;
  buildScene(sc, b);
  using V = DischargeCounter::Verdict;
  auto last_verdict = [&](bool falling) {
    std::vector<Vec3> x(b.model.bodies.size(), Vec3(0, 0, -1e4));
    std::vector<Vec3> v(b.model.bodies.size(), Vec3::Zero());
    for (size_t k = 0; k < b.particles.size(); ++k)
      x[b.particles[k]] = Vec3(0.03 + 0.0005 * k, 0, 0.005 + 0.01 * k);
    const int hung = b.particles[0];
    DischargeCounter c(sc, b, 0, 0);
    auto active = [](int) { return true; };
    auto remove = [](int) {};
    V verdict = V::Flowing;
    const double dt = 0.01, vz = 0.02;
    for (int n = 0; n * dt <= sc.discharge.blocked_after + 0.2; ++n) {
      const double up = falling || n % 2 == 0 ? -1 : 1;
      v[hung] = Vec3(0, 0, up * vz);
      x[hung] = Vec3(-0.021, 0, falling ? -0.004 - vz * dt * n : -0.004 + (n % 2) * 1e-5);
      verdict = c.update(n * dt, x, active, remove, &v);
    }
    return verdict;
  };
  CHECK(last_verdict(false) == V::Stopped);
  CHECK(last_verdict(true) == V::Flowing);
}
