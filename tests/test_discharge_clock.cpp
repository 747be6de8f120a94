// The discharge on the experiment's clock: a particle counts when its centre crosses the
// orifice plane going down, not when it is removed exit_depth below (result.h, CurvePoint).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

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
}
