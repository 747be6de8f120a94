// Bad input never gives a wrong answer: scene mistakes that once ran to a wrong "complete"
// (a name that is a path, zero-step runs, particles outside the container or inside each
// other, counts beyond memory) and snapshots of other particles are errors, each naming
// the file, the key or the bodies and what was expected.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/simulator.h"
#include "io/output_folder.h"
#include "io/snapshot.h"
#include "run/describe.h"
#include "run/runner.h"
#include "shapes/mesh_io.h"

using namespace facet;
using Catch::Matchers::Contains;

namespace {

const std::string kDrop = std::string(FACET_SOURCE_DIR) + "/scenes/calibration_drop_d6.toml";
const std::string kDemo = std::string(FACET_SOURCE_DIR) + "/scenes/demo.toml";

std::string scratch(const std::string& name) {
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/bad_input";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

// What facet check says: the first error, or the warnings when it passes.
std::string check(const std::string& path, const std::vector<std::string>& sets) {
  try {
    const Scene sc = loadScene(path, sets);
    BuiltScene b;
    buildScene(sc, b);
    checkFit(sc, b);
    std::string w;
    for (const std::string& s : b.warnings) w += "warning: " + s + "\n";
    return w.empty() ? "valid" : w;
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace

TEST_CASE("bad input: a scene name is a name, not a path", "[badinput]") {
  for (const char* name : {"\"../../etc/evil\"", "\"a/b\"", "\"..\"", "\"\""})
    CHECK_THAT(check(kDrop, {std::string("scene.name=") + name}),
               Contains("[scene] name") && Contains("no '/'"));
  CHECK(check(kDrop, {"scene.name=\"drop-2_b.v1\""}) == "valid");
}

TEST_CASE("bad input: stages that would run no step, or in an order that cannot work",
          "[badinput]") {
  CHECK_THAT(check(kDrop, {"run.duration=1e-7"}),
             Contains("[run] duration = 1e-07 s is shorter than one time step"));
  CHECK_THAT(check(kDemo, {"scene.stages=[]"}), Contains("stages = []") && Contains("default"));
  CHECK_THAT(check(kDemo, {"scene.stages=[\"fill\", \"settle\", \"discharge\"]"}),
             Contains("\"discharge\" needs \"open\" before it"));
  CHECK_THAT(check(kDemo, {"scene.stages=[\"settle\", \"fill\"]"}),
             Contains("\"fill\" must come first"));
  CHECK_THAT(check(kDemo, {"scene.stages=[\"fill\", \"fill\"]"}), Contains("\"fill\" twice"));
  // kn = 1e-30 N/m: a contact time of 1e15 s, not a time step of 1e12 s run for 0 steps.
  CHECK_THAT(check(kDrop, {"material.d6.kn=1e-30"}),
             Contains("the contact time is") && Contains("kn"));
}

TEST_CASE(
    "bad input: counts beyond memory or the silo are refused before anything is "
    "allocated",
    "[badinput]") {
  CHECK_THAT(check(kDemo, {"particles.d4.count=2147483648"}),
             Contains("[particles] count = 2147483648") && Contains("from 0 to 1000000"));
  CHECK_THAT(check(kDemo, {"particles.d4.count=600000", "particles.d6.count=600000"}),
             Contains("the sets add up to 12001"));
  // A set may be empty (a mix whose share of one kind is varied), but not every set.
  CHECK_THAT(check(kDemo, {"particles.d4.count=0", "particles.d6.count=0", "particles.d8.count=0",
                           "particles.d10.count=0", "particles.d20.count=0"}),
             Contains("every set has count = 0"));
  {
    const Scene sc = loadScene(kDemo, {"particles.d4.count=0"});
    BuiltScene b;
    buildScene(sc, b);
    checkFit(sc, b);
    int d4 = 0, others = 0;
    for (const ParticleSet& p : sc.particles) (p.name == "d4" ? d4 : others) += p.count;
    CHECK(d4 == 0);
    CHECK(static_cast<int>(b.particles.size()) == others);
  }
  // 900 000 dice would take about 0.4 GB; the silo volume refuses them first.
  CHECK_THAT(check(kDemo, {"particles.d4.count=900000"}),
             Contains("cannot fit in the silo") && Contains("m^3"));
}

TEST_CASE("bad input: particles or a fill region outside the container are errors", "[badinput]") {
  CHECK_THAT(check(kDrop, {"particles.d6.positions=[[0, 0, -0.2]]"}),
             Contains("position 1 (0, 0, -0.2) m is behind the plane wall 'floor'"));
  CHECK_THAT(
      check(kDemo, {"fill.region_min=[0.5, -0.01, 0.3]", "fill.region_max=[0.6, 0.01, 0.4]"}),
      Contains("[fill] region's corner") && Contains("outside the hopper's walls"));
  CHECK_THAT(
      check(kDemo, {"fill.region_min=[-0.1, -0.05, 0.3]", "fill.region_max=[0.1, 0.05, 0.4]"}),
      Contains("outside the plates"));
  CHECK_THAT(check(kDemo, {"fill.region_min=[-0.02, 0, -0.1]", "fill.region_max=[0.02, 0, 0.1]"}),
             Contains("below the orifice"));
  CHECK_THAT(check(kDemo, {"fill.region=\"silo\"", "fill.region_min=[-0.1, -0.005, 0.3]",
                           "fill.region_max=[0.1, 0.005, 0.4]"}),
             Contains("[fill] region") && Contains("not both"));
  CHECK_THAT(check(kDrop, {"fill.region=\"silo\""}), Contains("needs a [hopper]"));
  // Poured from above the top within the width: they fall in.
  CHECK(check(kDemo, {"fill.region_min=[-0.1, -0.005, 0.62]", "fill.region_max=[0.1, 0.005, 0.7]"})
            .find("region") == std::string::npos);
}

TEST_CASE(
    "bad input: particles placed into each other or a wall name the bodies and the "
    "depth, at check and at the start of a run",
    "[badinput]") {
  // The rounded d6 is 15.7 mm across faces: centres 15 mm apart overlap by 0.7 mm.
  const std::vector<std::string> two = {"particles.d6.count=2",
                                        "particles.d6.positions=[[0, 0, 0.1], [0, 0, 0.115]]"};
  CHECK_THAT(check(kDrop, two), Contains("particle 0 ('d6') and particle 1 ('d6') by 0.699 mm") &&
                                    Contains("mm") && Contains("place them apart"));
  CHECK_THAT(check(kDrop, {"particles.d6.positions=[[0, 0, 0.0068]]"}),
             Contains("and wall 1 ('floor') by 1.0"));
  CHECK_THAT(
      check(kDrop, {"particles.d6.count=2", "particles.d6.positions=[[0, 0, 0.1], [0, 0, 0.1]]"}),
      Contains("two placed at one point?"));
  // Not blamed on the time step when run: the runner refuses the same start.
  Scene sc = loadScene(kDrop, two);
  BuiltScene b;
  buildScene(sc, b);
  const RunResult r = runScene(sc, b, RunOptions{});
  CHECK(r.outcome == Outcome::Error);
  CHECK_THAT(r.message, Contains("overlap at the start") && !Contains("time step"));
  CHECK(r.steps == 0);
  // Resting contacts are not overlaps: a die 0.01 mm above the floor passes.
  CHECK(check(kDrop, {"particles.d6.positions=[[0, 0, 0.00786]]"}) == "valid");
}

TEST_CASE("bad input: a mesh in millimetres read as metres, and snapshots every step",
          "[badinput]") {
  // The study's d6 written in millimetres, loaded without unit_scale: a 24 m, 3e6 kg die.
  std::ifstream in(std::string(FACET_SOURCE_DIR) + "/shapes/d6.obj");
  std::ofstream out(scratch("d6_mm.obj"));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream v(line.substr(2));
    double x, y, z;
    v >> x >> y >> z;
    out << "v " << 1000 * x << " " << 1000 * y << " " << 1000 * z << "\n";
  }
  in.clear();
  in.seekg(0);
  while (std::getline(in, line))
    if (line.rfind("f ", 0) == 0) out << line << "\n";
  out.close();
  const std::string mesh = "particles.d6.shape=\"" + scratch("d6_mm.obj") + "\"";
  CHECK_THAT(check(kDrop, {mesh}), Contains("m across") && Contains("unit_scale = 0.001"));
  CHECK(check(kDrop, {mesh, "particles.d6.unit_scale=0.001"}).find("unit_scale") ==
        std::string::npos);
  CHECK_THAT(check(kDrop, {"output.snapshot_interval=1e-9"}),
             Contains("a snapshot every step") && Contains("snapshots, about"));
}

TEST_CASE(
    "bad input: a folder as the scene or the snapshot, and a snapshot of other "
    "particles",
    "[badinput]") {
  CHECK_THAT(check(std::string(FACET_SOURCE_DIR) + "/scenes", {}), Contains("is a folder"));
  Scene sc = loadScene(kDrop);
  BuiltScene b;
  buildScene(sc, b);
  SnapshotInfo info;
  CHECK_THROWS_WITH(readSnapshot(std::string(FACET_SOURCE_DIR) + "/scenes", b.model, info),
                    Contains("is a folder"));
  // A snapshot of the same body count but another die: refused by its fingerprint.
  Simulator sim(b.model);
  const std::string path = scratch("d6.facet");
  writeSnapshot(path, b.model, sim.state(), info);
  CHECK_NOTHROW(readSnapshot(path, b.model, info));
  Scene other = loadScene(kDrop, {"particles.d6.shape=\"../shapes/d8_rounded.obj\""});
  BuiltScene ob;
  buildScene(other, ob);
  CHECK_THROWS_WITH(readSnapshot(path, ob.model, info),
                    Contains("of other particles than this scene's"));
  Scene denser = loadScene(kDrop, {"material.d6.density=1200"});
  BuiltScene db;
  buildScene(denser, db);
  CHECK_THROWS_WITH(readSnapshot(path, db.model, info), Contains("fingerprint"));
  // An edited snapshot that puts the die into the floor is refused at the run's start.
  State s = sim.state();
  s.x[b.particles[0]].z() = 0.0072;  // 0.65 mm into the floor
  writeSnapshot(path, b.model, s, info);
  RunOptions o;
  o.from = path;
  const RunResult r = runScene(sc, b, o);
  CHECK(r.outcome == Outcome::Error);
  CHECK_THAT(r.message, Contains(path) && Contains("and wall 1 ('floor')"));
  // A die at rest on the floor after a run (its overlap m g / kn) starts.
  RunOptions rest;
  rest.out_dir = scratch("rest");
  std::filesystem::remove_all(rest.out_dir);
  sc.run.duration = 1.4;  // the drop, its bounces and rest
  REQUIRE(runScene(sc, b, rest).outcome == Outcome::Complete);
  o.from = rest.out_dir + "/final.facet";
  sc.run.duration = 0.01;
  const RunResult ok = runScene(sc, b, o);
  INFO(ok.message);
  CHECK(ok.outcome == Outcome::Complete);
}

TEST_CASE("bad input: an output folder is locked while written, and never mixes two runs",
          "[badinput]") {
  const std::string dir = scratch("folder");
  std::filesystem::remove_all(dir);
  {
    const OutputFolder a(dir, false);
    CHECK_THROWS_WITH(OutputFolder(dir, true), Contains("another facet run is writing"));
    std::ofstream(dir + "/summary.json") << "{}";
    std::filesystem::create_directories(dir + "/snapshots");
    std::ofstream(dir + "/snapshots/state_0000.facet") << "x";
  }
  CHECK_THROWS_WITH(OutputFolder(dir, false),
                    Contains("holds the outputs of an earlier run (summary.json, snapshots)") &&
                        Contains("--replace"));
  CHECK_THROWS_WITH(OutputFolder(dir, true, dir + "/snapshots/state_0000.facet"),
                    Contains("holds the snapshot to start from"));
  std::ofstream(dir + "/notes.txt") << "the user's own file";
  {
    const OutputFolder c(dir, true);
    CHECK(c.replaced() == "summary.json, snapshots");
  }
  CHECK(!std::filesystem::exists(dir + "/summary.json"));
  CHECK(!std::filesystem::exists(dir + "/snapshots"));
  CHECK(std::filesystem::exists(dir + "/notes.txt"));  // not facet's: kept
  CHECK_NOTHROW(OutputFolder(dir, false));
  std::ofstream(scratch("a_file")) << "x";
  CHECK_THROWS_WITH(OutputFolder(scratch("a_file"), false), Contains("is not a folder"));
}

TEST_CASE(
    "bad input: rotation and tilt turn a mesh as its file draws it, not its principal "
    "axes",
    "[badinput]") {
  // The d10's two equal moments leave its principal axes free about z: facet's come out
  // turned 90 degrees from the file's. A rotation worked out from the file must place the
  // file's vertices where the file's geometry says.
  const std::string d10 = std::string(FACET_SOURCE_DIR) + "/shapes/d10_rounded.obj";
  const MeshShape file = loadMeshShape(d10);
  for (const std::string& turn :
       {std::string("particles.d6.rotation=[1, 2, 3, 40]"), std::string("particles.d6.tilt=25")}) {
    INFO(turn);
    Scene sc = loadScene(kDrop, {"particles.d6.shape=\"../shapes/d10_rounded.obj\"", turn});
    BuiltScene b;
    buildScene(sc, b);
    const Body& body = b.model.bodies[b.particles[0]];
    const Shape& sh = b.model.shapes[body.shape];
    const Quat turnq =
        sc.particles[0].rotation_deg != 0
            ? Quat(Eigen::AngleAxisd(sc.particles[0].rotation_deg * kPi / 180,
                                     sc.particles[0].rotation_axis))
            : Quat(Eigen::AngleAxisd(sc.particles[0].tilt_deg * kPi / 180, Vec3::UnitY()));
    // Every file vertex, turned about the centre of mass, is a vertex of the placed body.
    for (const Vec3& v : file.hull.verts()) {
      const Vec3 want = turnq * (v - sh.input_com) + body.x0;
      double best = 1e300;
      for (const Vec3& c : sh.core.verts())
        best = std::min(best, (body.q0 * c + body.x0 - want).norm());
      CHECK(best < 1e-9);  // m: round-off of the centre of mass (1e-12 m); the bug was mm
    }
  }
}

TEST_CASE("bad input: cohesion on sharp polyhedra under the volume law is refused, not ignored",
          "[badinput]") {
  // The volume law acts on the overlap alone; it once ran such a scene with no cohesion at all.
  const std::vector<std::string> cohesive = {"material.d6.cohesion_force=0.01",
                                             "material.d6.cohesion_distance=0.0005"};
  std::vector<std::string> sharp = cohesive;
  sharp.push_back("particles.d6.shape=\"../shapes/d6.obj\"");
  CHECK_THAT(check(kDrop, sharp), Contains("calibration_drop_d6.toml") &&
                                      Contains("cohesion between materials 'd6' and") &&
                                      Contains("volume law for sharp polyhedra has no cohesion") &&
                                      Contains("rounding"));
  // The same die rounded takes the cohesion, and the sharp one without it runs.
  CHECK_THAT(check(kDrop, cohesive), !Contains("cohesion"));
  CHECK_THAT(check(kDrop, {"particles.d6.shape=\"../shapes/d6.obj\""}), !Contains("cohesion"));
}
