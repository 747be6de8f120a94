// The conical CAD hopper's scene (seeds.md study 4, scenes/cone_hopper_spheres.toml): a gate
// that is a [[wall]], a round orifice, the particles' crossings in bodies.csv, shear moduli
// as printed, and the Verlet list that makes a mesh hopper affordable.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/simulator.h"
#include "core/state.h"
#include "run/runner.h"
#include "scene/scene.h"

using namespace facet;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

const std::string kCone = std::string(FACET_SOURCE_DIR) + "/scenes/cone_hopper_spheres.toml";

std::string scratch(const std::string& name) {
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/cone_hopper";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string p = scratch(name + ".toml");
  std::ofstream(p) << text;
  return p;
}

std::string errorOf(const std::string& path, const std::vector<std::string>& sets = {}) {
  try {
    const Scene sc = loadScene(path, sets);
    BuiltScene b;
    buildScene(sc, b);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

// One ball resting on a gate plane at z = 0 (linear law: it sits m g / kn deep), the
// gate removed at once; the discharge clock of a round 4 cm orifice.
const char* kBallOnGate = R"([scene]
dt = "auto"
stages = ["open", "discharge"]

[[material]]
name = "m"
density = 1000            # kg/m^3
kn = 1e5                  # N/m
restitution = 0.5
friction = 0.3

[[particles]]
name = "ball"
shape = "sphere"
diameter = 0.01           # m
count = 1
material = "m"
positions = [[0.0, 0.0, 0.005]]

[[wall]]
name = "gate"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "m"
gate = true

[discharge]
orifice = 0.04            # m
exit_depth = 0.01         # m
)";

// The fields of the one data row of bodies.csv, by column name.
std::map<std::string, std::string> bodyRow(const std::string& path) {
  std::ifstream f(path);
  std::string head, row;
  std::getline(f, head);
  std::getline(f, row);
  std::map<std::string, std::string> out;
  std::stringstream h(head), r(row);
  std::string k, v;
  while (std::getline(h, k, ',')) {
    if (!std::getline(r, v, ',')) v.clear();
    out[k] = v;
  }
  return out;
}

}  // namespace

TEST_CASE("a gate that is a wall: the ball falls freely through the orifice plane once it goes",
          "[scene][cone]") {
  const Scene sc = loadScene(write("ball_on_gate", kBallOnGate));
  BuiltScene b;
  buildScene(sc, b);
  REQUIRE(b.gate >= 0);
  RunOptions o;
  o.out_dir = scratch("ball_on_gate_out");
  const RunResult r = runScene(sc, b, o);
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::Complete);
  CHECK(r.discharged == 1);
  // Placed at z = R touching the gate (no overlap) and opened before any step: a free fall
  // from rest through R to z = 0, t = sqrt(2 R / g), v = -g t. The crossing time is
  // interpolated between steps, the velocity taken at the first step below the plane:
  // within one step (dt about 1e-5 s here) and g dt.
  const double g = 9.81, R = 0.005, t = std::sqrt(2 * R / g);
  const auto row = bodyRow(o.out_dir + "/bodies.csv");
  const double dt = b.model.options.dt;
  CHECK_THAT(std::stod(row.at("crossed_orifice_s")), WithinAbs(t, dt));
  CHECK_THAT(std::stod(row.at("vz_crossing_m_s")), WithinAbs(-g * t, g * dt));
  CHECK_THAT(std::stod(row.at("z_at_open_m")), WithinAbs(R, 1e-12));
  CHECK_THAT(std::stod(row.at("equivalent_diameter_m")), WithinRel(2 * R, 1e-12));
  CHECK(row.at("set") == "ball");
}

TEST_CASE("a round orifice: a ball wider than the opening blocks it, and the run says so",
          "[scene][cone]") {
  // A 6 cm ball on the 4 cm opening of the conical mesh: it rests on the cone over the hole.
  std::string text = kBallOnGate;
  text.replace(text.find("diameter = 0.01"), 15, "diameter = 0.06");
  text.replace(text.find("[[0.0, 0.0, 0.005]]"), 19, "[[0.0, 0.0, 0.05]]");
  text +=
      "blocked_after = 0.3\nmax_time = 2\n\n[[wall]]\nname = \"hopper\"\ntype = \"mesh\"\n"
      "file = \"" +
      std::string(FACET_SOURCE_DIR) +
      "/scenes/meshes/cone_hopper.stl\"\nunit_scale = 0.001\nmaterial = \"m\"\n";
  const std::string stages = "stages = [\"open\", \"discharge\"]";
  text.replace(text.find(stages), stages.size(), "stages = [\"run\", \"open\", \"discharge\"]");
  text += "\n[run]\nduration = 0.5\n";
  const Scene sc = loadScene(write("ball_blocks", text));
  BuiltScene b;
  buildScene(sc, b);
  const RunResult r = runScene(sc, b, RunOptions{});
  INFO(r.message);
  CHECK(r.outcome == Outcome::Blocked);
  CHECK(r.discharged == 0);
  CHECK_THAT(r.message, Contains("1 resting over the orifice"));
}

TEST_CASE("shear_modulus as printed: Young's modulus 2 G (1 + nu)", "[scene][cone]") {
  const Scene sc = loadScene(kCone);
  const Material* particle = nullptr;
  const Material* steel = nullptr;
  for (const Material& m : sc.materials) (m.name == "particle" ? particle : steel) = &m;
  REQUIRE(particle);
  REQUIRE(steel);
  CHECK_THAT(particle->youngs, WithinRel(2 * 1e10 * 1.35, 1e-15));
  CHECK_THAT(steel->youngs, WithinRel(2 * 1e8 * 1.3, 1e-15));
  CHECK_THAT(errorOf(kCone, {"material.particle.youngs=1e9"}),
             Contains("shear_modulus") && Contains("not both"));
}

TEST_CASE("a Verlet list (broadphase_skin) gives the same bits with Bullet asked far less",
          "[scene][cone]") {
  // 250 spheres poured into the meshed cone for 0.1 s (G = 1e7 Pa: a 4.8 us step), with and
  // without the skin: the same state bit for bit, the broadphase run on a small share of the
  // steps.
  auto pour = [](double skin, long& runs, long& steps) {
    const Scene sc = loadScene(
        kCone, {"material.particle.shear_modulus=1e7", "particles.r3mm.count=50",
                "particles.r3_5mm.count=50", "particles.r4mm.count=50", "particles.r4_5mm.count=50",
                "particles.r5mm.count=50", "method.broadphase_skin=" + std::to_string(skin)});
    BuiltScene b;
    buildScene(sc, b);
    Simulator sim(b.model);
    // Dropped from a lattice in the cone, 1.1 cm apart.
    int k = 0;
    for (int i : b.particles) {
      const int ix = k % 7, iy = (k / 7) % 7, iz = k / 49;
      sim.activate(i, Vec3(-0.033 + 0.011 * ix, -0.033 + 0.011 * iy, 0.08 + 0.011 * iz),
                   Quat::Identity());
      ++k;
    }
    while (sim.state().time < 0.1) sim.step();
    runs = sim.broadphaseRuns();
    steps = sim.state().step;
    return stateHash(sim.state());
  };
  long runs0, steps0, runs1, steps1;
  const uint64_t plain = pour(0, runs0, steps0);
  const uint64_t verlet = pour(3e-4, runs1, steps1);
  CHECK(plain == verlet);
  CHECK(steps0 == steps1);
  CHECK(runs0 >= steps0);  // every step (and the first forces)
  INFO("broadphase runs with the skin: " << runs1 << " in " << steps1 << " steps");
  CHECK(runs1 < steps1 / 5);
}

TEST_CASE("bad input: a gate wall and a round orifice, each mistake named", "[scene][cone]") {
  const std::string base = kBallOnGate;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = base;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  const std::string mesh = "\n[[wall]]\nname = \"hopper\"\ntype = \"mesh\"\nfile = \"" +
                           std::string(FACET_SOURCE_DIR) +
                           "/scenes/meshes/cone_hopper_32.stl\"\nunit_scale = 0.001\n"
                           "material = \"m\"\n";
  CHECK(errorOf(write("gate_ok", base)) == "no error");
  CHECK_THAT(errorOf(write("gate_mesh", base + mesh + "gate = true\n")),
             Contains("[wall]") && Contains("gate") && Contains("not a mesh"));
  CHECK_THAT(errorOf(write("gate_two", base + "\n[[wall]]\nname = \"second\"\ntype = \"plane\"\n"
                                              "material = \"m\"\ngate = true\n")),
             Contains("a second gate: 'gate' is one already"));
  CHECK_THAT(errorOf(write("gate_high", with("point = [0.0, 0.0, 0.0]", "point = [0, 0, 0.01]"))),
             Contains("'gate'") && Contains("z = 0") && Contains("point z = 0.01 m"));
  CHECK_THAT(errorOf(write("gate_no_orifice", with("orifice = 0.04            # m\n", ""))),
             Contains("[discharge] orifice: missing") && Contains("'gate'"));
  CHECK_THAT(errorOf(write("gate_slide", base + "\n[open]\ngate = \"slide\"\n")),
             Contains("'gate' is a plane") && Contains("make it a box"));
  CHECK_THAT(errorOf(write("gate_none", with("gate = true\n", ""))),
             Contains("stage \"open\" needs a [hopper]") && Contains("gate = true"));
  CHECK_THAT(
      errorOf(std::string(FACET_SOURCE_DIR) + "/scenes/demo.toml", {"discharge.orifice=0.1"}),
      Contains("the [hopper] gives the orifice"));
  // A box gate whose top is the orifice plane slides; one whose top is not is refused.
  const std::string box =
      with("type = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]",
           "type = \"box\"\ncenter = [0.0, 0.0, -0.005]\n"
           "half_extents = [0.05, 0.05, 0.005]");
  CHECK(errorOf(write("gate_box", box + "\n[open]\ngate = \"slide\"\n")) == "no error");
  CHECK_THAT(errorOf(write("gate_box_low", box), {"wall.gate.center=[0, 0, -0.01]"}),
             Contains("this box's top is at z = -0.005 m"));
}
