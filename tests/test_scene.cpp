// Scene files: every kind of bad input is an error naming the file, the line, the key and
// the value; the hopper builder's geometry against its closed form; stages (fill without
// overlap, discharge, blockage), snapshots and Ctrl-C.
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench/bullet_dynamics.h"
#include "core/simulator.h"
#include "io/snapshot.h"
#include "run/fill.h"
#include "run/runner.h"

using namespace facet;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

const char* kBase = R"([scene]
name = "test"
seed = 3
dt = "auto"

[[material]]
name = "ball"
density = 1000
kn = 1e4
restitution = 0.5
friction = 0.3

[[material]]
name = "wall"
density = 1000
kn = 1e4
restitution = 0.5
friction = 0.3

[[particles]]
name = "ball"
shape = "sphere"
diameter = 0.01
count = 20
material = "ball"

[hopper]
width = 0.1
height = 0.2
gap = 0.012
half_angle = 30
orifice = 0.04
material = "wall"

[fill]
rate = 2000

[settle]
ke_per_particle = 1e-7
max_time = 1.0

[discharge]
max_time = 2.0
blocked_after = 0.3
)";

std::string scratchDir() {
  const std::string d = std::string(FACET_SCRATCH_DIR) + "/scenes";
  std::filesystem::create_directories(d);
  return d;
}

std::string writeScene(const std::string& name, const std::string& text) {
  const std::string p = scratchDir() + "/" + name + ".toml";
  std::ofstream(p) << text;
  return p;
}

// kBase with the line starting with `from` replaced (or `to` appended after [section]).
std::string edited(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  const auto end = s.find('\n', at);
  return s.substr(0, at) + to + s.substr(end);
}

int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

std::string errorOf(const std::string& path, const std::vector<std::string>& sets = {}) {
  try {
    const Scene sc = loadScene(path, sets);
    BuiltScene b;
    buildScene(sc, b);
    checkFit(sc, b);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("scene errors name the file, the line, the key, the value and what was expected",
          "[scene]") {
  struct Case {
    std::string from, to, expect;
  } cases[] = {
      {"friction = 0.3", "frictoin = 0.3", "unknown key 'frictoin' (did you mean 'friction'?)"},
      {"count = 20", "count = \"many\"", "count = \"many\": expected a whole number"},
      {"kn = 1e4", "kn = -5", "kn = -5: expected a value > 0 N/m"},
      {"restitution = 0.5", "restitution = 1.5", "restitution = 1.5: expected a value in (0, 1]"},
      {"restitution = 0.5", "restitution = 0", "restitution = 0: expected a value in (0, 1]"},
      {"friction = 0.3", "friction = -0.1", "friction = -0.1: expected a value >= 0"},
      {"density = 1000", "density = 0", "density = 0: expected a value > 0 kg/m^3"},
      {"orifice = 0.04", "orifice = 0.2", "orifice = 0.2: expected an orifice smaller than"},
      {"shape = \"sphere\"", "shape = \"no_such_die.obj\"", "no such file"},
      {"material = \"ball\"", "material = \"steel\"", "no [[material]] has this name"},
      {"half_angle = 30", "half_angle = 120", "expected 0 < half_angle <= 90"},
      {"dt = \"auto\"", "dt = \"fast\"", "expected \"auto\" or a time step in s"},
      {"dt = \"auto\"", "threads = 1099511627776\ndt = \"auto\"",
       "threads = 1099511627776: expected a thread count from 1 to 1024"},
      {"dt = \"auto\"", "threads = -1\ndt = \"auto\"",
       "threads = -1: expected a whole number >= 0"},
  };
  for (const Case& c : cases) {
    const std::string text = edited(c.from, c.to);
    const std::string path = writeScene("bad", text);
    const std::string e = errorOf(path);
    INFO(c.to << "\n" << e);
    CHECK_THAT(e, Contains(path + ":" + std::to_string(lineOf(text, c.to)) + ":"));
    CHECK_THAT(e, Contains(c.expect));
  }
}

TEST_CASE("scene errors: syntax, tables, fit, stability and --set", "[scene]") {
  const std::string bad = writeScene("syntax", std::string(kBase) + "\n[fill\n");
  CHECK_THAT(errorOf(bad), Contains("TOML syntax") && Contains(bad + ":"));
  CHECK_THAT(errorOf(writeScene("table", std::string(kBase) + "\n[hoper]\nwidth = 1\n")),
             Contains("unknown table or key 'hoper'"));
  CHECK_THAT(errorOf(scratchDir() + "/none.toml"), Contains("no such scene file"));
  // A sphere wider than the plate gap fits in no orientation.
  CHECK_THAT(errorOf(writeScene("fat", edited("diameter = 0.01", "diameter = 0.013"))),
             Contains("cannot fit between the plates"));
  // 2000 spheres do not fit in a 0.1 x 0.2 x 0.012 m silo.
  CHECK_THAT(errorOf(writeScene("many", edited("count = 20", "count = 2000"))),
             Contains("cannot fit in the silo"));
  // dt above the stability limit is refused with the limit.
  const std::string dt = writeScene("dt", edited("dt = \"auto\"", "dt = 1e-3"));
  CHECK_THAT(errorOf(dt), Contains(dt + ":4: [scene] dt = 0.001: time step dt = 0.001 s exceeds "
                                        "the stability limit"));
  const std::string ok = writeScene("ok", kBase);
  CHECK(errorOf(ok) == "no error");
  CHECK_THAT(errorOf(ok, {"hopper.orifice=0.5"}), Contains("--set: [hopper] orifice = 0.5"));
  CHECK_THAT(errorOf(ok, {"particles.nothing.count=3"}), Contains("no entry named"));
  CHECK_THAT(errorOf(ok, {"hopper.orifice"}), Contains("expected key.path=value"));
}

TEST_CASE("overrides from --set: by table path and by particle-set name", "[scene]") {
  const std::string ok = writeScene("ok", kBase);
  const Scene sc = loadScene(ok, {"hopper.half_angle=45", "particles.ball.count=7",
                                  "method.patch_law=point", "scene.dt=2e-5"});
  CHECK(sc.hopper.half_angle_deg == 45);
  CHECK(sc.particles[0].count == 7);
  CHECK(sc.options.patch_law == PatchLaw::PerPoint);
  CHECK_FALSE(sc.dt_auto);
  CHECK(sc.dt == 2e-5);
}

TEST_CASE("hopper builder: the wedge walls' inner faces run from the orifice to the side walls",
          "[scene]") {
  for (double angle : {30.0, 60.0, 90.0}) {
    INFO("half-angle " << angle);
    const Scene sc = loadScene(
        writeScene("h", edited("half_angle = 30", "half_angle = " + std::to_string(angle))));
    BuiltScene b;
    buildScene(sc, b);
    const double hw = 0.05, ho = 0.02;
    const double zw = angle >= 90 ? 0 : (hw - ho) / std::tan(angle * kPi / 180);
    CHECK_THAT(sc.hopper.wedgeHeight(), WithinAbs(zw, 1e-15));
    // Distance from a point to a wall body's box, in that box's frame (0 on its surface).
    auto onFace = [&](const std::string& name, const Vec3& p) {
      for (const Body& w : b.model.bodies) {
        const Shape& s = b.model.shapes[w.shape];
        if (s.name != name) continue;
        const Vec3 local = w.q0.conjugate() * (p - w.x0);
        double d = -1e300;
        for (const PolyFace& f : s.core.faces()) d = std::max(d, f.normal.dot(local) - f.offset);
        return d;
      }
      return 1e300;
    };
    // The +x wedge wall: its face passes through the orifice edge and the side wall's foot.
    CHECK_THAT(onFace("hopper wall +x", Vec3(ho, 0, 0)), WithinAbs(0, 1e-12));
    CHECK_THAT(onFace("hopper wall +x", Vec3(hw, 0, zw)), WithinAbs(0, 1e-12));
    CHECK_THAT(onFace("hopper wall -x", Vec3(-ho, 0, 0)), WithinAbs(0, 1e-12));
    CHECK_THAT(onFace("side wall +x", Vec3(hw, 0, 0.5 * (zw + 0.2))), WithinAbs(0, 1e-12));
    // The orifice is open: a point just inside its edge is outside every wall but the gate.
    CHECK(onFace("hopper wall +x", Vec3(ho - 1e-4, 0, -1e-4)) > 0);
    CHECK_THAT(onFace("gate", Vec3(0, 0, 0)), WithinAbs(0, 1e-12));
  }
}

TEST_CASE("fill pours every particle without overlap; a wide orifice empties the silo", "[scene]") {
  const Scene sc = loadScene(writeScene("flow", kBase));
  BuiltScene b;
  buildScene(sc, b);
  RunOptions o;
  o.out_dir = scratchDir() + "/flow_out";
  std::filesystem::remove_all(o.out_dir);
  const RunResult r = runScene(sc, b, o);
  INFO(r.message);
  CHECK(r.outcome == Outcome::Complete);
  CHECK(r.discharged == 20);
  CHECK_THAT(r.fraction, WithinRel(1.0, 1e-12));
  CHECK_THAT(r.discharged_mass, WithinRel(20 * 1000 * kPi / 6 * 1e-6, 1e-12));
  REQUIRE(r.curve.size() > 3);
  for (size_t k = 1; k < r.curve.size(); ++k) CHECK(r.curve[k].mass >= r.curve[k - 1].mass);
  CHECK(r.flow_rate_mass > 0);
  // The packing on the flat, closed orifice: 20 spheres of 1 cm in a 10 cm wide slice of one
  // layer in depth hold about two rows; the free surface is 1 to 4 diameters up.
  CHECK(r.packing_height > 0.01);
  CHECK(r.packing_height < 0.04);
  for (const char* f : {"summary.json", "discharge.csv", "log.txt", "final.facet", "final.vtp",
                        "final_contacts.vtp", "settled.facet"})
    CHECK(std::filesystem::exists(o.out_dir + "/" + f));
  for (const auto& e : std::filesystem::directory_iterator(o.out_dir))
    CHECK_THAT(e.path().string(), !Contains(".partial"));
}

TEST_CASE("fill: particles enter without initial overlap", "[scene]") {
  // No gravity: what the fill places stays where it was put.
  const Scene sc =
      loadScene(writeScene("fill", kBase), {"scene.gravity=[0, 0, 0]", "scene.stages=[\"fill\"]",
                                            "particles.ball.count=20", "fill.rate=1e6"});
  BuiltScene b;
  buildScene(sc, b);
  RunOptions o;
  o.out_dir = scratchDir() + "/fill_out";
  const RunResult r = runScene(sc, b, o);
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::Complete);
  SnapshotInfo info;
  const State s = readSnapshot(o.out_dir + "/final.facet", b.model, info);
  int active = 0;
  for (int i : b.particles) {
    active += s.active[i];
    for (int j : b.particles)
      if (i < j) CHECK((s.x[i] - s.x[j]).norm() >= 0.01);
    CHECK(std::abs(s.x[i].y()) <= 0.006 - 0.005 + 1e-12);  // between the plates
  }
  CHECK(active == 20);
  // Without gravity the region (the silo's top quarter) holds about two dozen: 60 cannot
  // enter, and the run says so instead of overlapping them.
  const Scene full = loadScene(writeScene("fill", kBase),
                               {"scene.gravity=[0, 0, 0]", "scene.stages=[\"fill\"]",
                                "particles.ball.count=60", "fill.rate=1e6", "fill.max_time=0.02"});
  BuiltScene b2;
  buildScene(full, b2);
  const RunResult r2 = runScene(full, b2, RunOptions{});
  CHECK(r2.outcome == Outcome::Error);
  CHECK_THAT(r2.message, Contains("particles cannot fit in the fill region"));
  // region = "silo": anywhere inside the hopper, the wedge included, so the 60 enter, each
  // inside the walls (its centre at least a radius from them: no wall overlap) and none in
  // another; some of them below the top quarter.
  const Scene silo =
      loadScene(writeScene("fill", kBase),
                {"scene.gravity=[0, 0, 0]", "scene.stages=[\"fill\"]", "particles.ball.count=60",
                 "fill.rate=1e6", "fill.region=\"silo\""});
  BuiltScene b3;
  buildScene(silo, b3);
  RunOptions o3;
  o3.out_dir = scratchDir() + "/fill_silo";
  const RunResult r3 = runScene(silo, b3, o3);
  INFO(r3.message);
  REQUIRE(r3.outcome == Outcome::Complete);
  const State s3 = readSnapshot(o3.out_dir + "/final.facet", b3.model, info);
  const double quarter = fillRegion(sc, b).lo.z();
  int low = 0;
  for (int i : b3.particles) {
    REQUIRE(s3.active[i]);
    const Vec3& x = s3.x[i];
    CHECK(x.z() > 0.005);
    const double th = silo.hopper.half_angle_deg * kPi / 180;
    // The wedge wall's distance from the centre, horizontally |x| to its line, times cos.
    CHECK((silo.hopper.halfWidthAt(x.z()) - std::abs(x.x())) * std::cos(th) >= 0.005 - 1e-9);
    low += x.z() < quarter;
    for (int j : b3.particles)
      if (i < j) CHECK((x - s3.x[j]).norm() >= 0.01);
  }
  CHECK(low > 10);
}

TEST_CASE("an orifice narrower than a particle blocks, and the run says so", "[scene]") {
  const Scene sc = loadScene(writeScene("block", edited("orifice = 0.04", "orifice = 0.008")));
  BuiltScene b;
  buildScene(sc, b);
  const RunResult r = runScene(sc, b, RunOptions{});
  CHECK(r.outcome == Outcome::Blocked);
  CHECK(r.blocked);
  CHECK(r.discharged == 0);
  CHECK_THAT(r.blocked_at, WithinAbs(0, 1e-12));  // nothing ever left
  CHECK_THAT(r.message, Contains("blocked"));
}

TEST_CASE("a snapshot reloads: the discharge from it matches the uninterrupted run", "[scene]") {
  const std::string path = writeScene("snap", kBase);
  const Scene sc = loadScene(path);
  BuiltScene b1;
  buildScene(sc, b1);
  RunOptions o1;
  o1.out_dir = scratchDir() + "/snap_full";
  const RunResult full = runScene(sc, b1, o1);
  REQUIRE(full.outcome == Outcome::Complete);
  BuiltScene b2;
  buildScene(sc, b2);
  RunOptions o2;
  o2.from = o1.out_dir + "/settled.facet";
  const RunResult again = runScene(sc, b2, o2);
  REQUIRE(again.outcome == Outcome::Complete);
  CHECK(again.discharged == full.discharged);
  CHECK_THAT(again.open_time, WithinAbs(full.open_time, 1e-12));
  REQUIRE(again.curve.size() == full.curve.size());
  // The restart carries positions, velocities, springs and forces to 17 digits: the same
  // particles leave at the same samples.
  for (size_t k = 0; k < full.curve.size(); ++k) {
    CHECK(again.curve[k].particles == full.curve[k].particles);
    CHECK_THAT(again.curve[k].t, WithinAbs(full.curve[k].t, 1e-12));
  }
  CHECK_THAT(again.flow_rate_mass, WithinRel(full.flow_rate_mass, 1e-6));
  // Another scene's snapshot is refused.
  BuiltScene b3;
  buildScene(loadScene(path, {"particles.ball.count=5"}), b3);
  SnapshotInfo info;
  CHECK_THROWS_WITH(readSnapshot(o2.from, b3.model, info), Contains("bodies"));
}

TEST_CASE("Ctrl-C stops the run cleanly: complete files that say where it stopped", "[scene]") {
  const Scene sc = loadScene(writeScene("stop", kBase));
  BuiltScene b;
  buildScene(sc, b);
  std::atomic<bool> stop{true};
  RunOptions o;
  o.out_dir = scratchDir() + "/stop_out";
  std::filesystem::remove_all(o.out_dir);
  o.stop = &stop;
  const RunResult r = runScene(sc, b, o);
  CHECK(r.outcome == Outcome::Interrupted);
  CHECK_THAT(r.message, Contains("stage fill"));
  std::ifstream in(o.out_dir + "/summary.json");
  std::stringstream js;
  js << in.rdbuf();
  CHECK_THAT(js.str(), Contains("\"status\": \"interrupted\""));
  CHECK_THAT(js.str(), Contains("}\n"));
}

TEST_CASE("calibration scenes recover the study's inputs: drop, slide and roll-out tests",
          "[scene]") {
  struct Case {
    const char* file;
    double tolerance;  // relative, on the measured value against the input
  } cases[] = {
      {"calibration_drop_sphere.toml", 0.01},  // a sphere: one contact point
      {"calibration_drop_d6.toml", 0.03},      // a cube on its face: the patch law's four corners
      {"calibration_slide_d6.toml", 0.02},     // slip at 1e-5 m: within 0.3 deg of atan(mu)
  };
  for (const Case& c : cases) {
    INFO(c.file);
    const Scene sc = loadScene(std::string(FACET_SOURCE_DIR) + "/scenes/" + c.file);
    BuiltScene b;
    buildScene(sc, b);
    const RunResult r = runScene(sc, b, RunOptions{});
    INFO(r.measured.detail);
    REQUIRE(r.measured.done);
    CHECK_THAT(r.measured.value, WithinRel(sc.measure.expected, c.tolerance));
  }
  // Roll-out: h / D counts only the flat; with the ramp's share of the rolling loss,
  // m g h = mu_r m g (D + h / tan theta), it recovers mu_r within 3 %.
  const Scene sc =
      loadScene(std::string(FACET_SOURCE_DIR) + "/scenes/calibration_rollout_sphere.toml");
  BuiltScene b;
  buildScene(sc, b);
  const RunResult r = runScene(sc, b, RunOptions{});
  REQUIRE(r.measured.done);
  CHECK(r.measured.value > sc.measure.expected);  // the raw h / D overestimates
  CHECK_THAT(r.measured.corrected, WithinRel(0.019, 0.03));
}

TEST_CASE("angle of repose: the measured slope of a built 30-degree heap", "[scene]") {
  // Spheres stacked in columns whose tops follow z = tan(30 deg) (x - 0.06) + 0.01 beside a
  // 12 cm orifice in a 40 cm flat-bottomed rig; no gravity, so they stay as placed.
  const double d = 0.01, slope = std::tan(30 * kPi / 180);
  std::ostringstream pos;
  int count = 0;
  pos << "[";
  for (int side : {-1, 1})
    for (double x = 0.065; x < 0.195; x += d) {
      const double top = 0.01 + slope * (x - 0.06);
      for (double z = 0.5 * d; z + 0.5 * d <= top + 1e-9; z += d) {
        pos << (count ? ", " : "") << "[" << side * x << ", 0.0, " << z << "]";
        ++count;
      }
    }
  pos << "]";
  const Scene sc =
      loadScene(writeScene("heap", kBase),
                {"scene.gravity=[0, 0, 0]", "scene.stages=[\"run\"]", "run.duration=1e-4",
                 "hopper.width=0.4", "hopper.half_angle=90", "hopper.orifice=0.12",
                 "particles.ball.count=" + std::to_string(count),
                 "particles.ball.positions=" + pos.str(), "measure.type=\"repose\""});
  BuiltScene b;
  buildScene(sc, b);
  const RunResult r = runScene(sc, b, RunOptions{});
  INFO(r.measured.detail);
  REQUIRE(r.measured.done);
  // Columns of whole spheres make a staircase: the fitted slope is within 2 degrees.
  CHECK_THAT(r.measured.value, WithinAbs(30, 2));
}

TEST_CASE("a wall from a mesh file: a sphere rests on its triangles at z = R - m g / kn",
          "[scene]") {
  // An open mesh in millimetres: a 40 x 40 cm square of two triangles, scaled to metres.
  const std::string mesh = scratchDir() + "/floor_mm.obj";
  std::ofstream(mesh) << "v -200 -200 0\nv 200 -200 0\nv 200 200 0\nv -200 200 0\n"
                         "f 1 2 3\nf 1 3 4\n";
  std::string text = kBase;
  text = text.substr(0, text.find("[hopper]"));
  text +=
      "[[wall]]\ntype = \"mesh\"\nfile = \"floor_mm.obj\"\nunit_scale = 0.001\n"
      "material = \"wall\"\n\n[run]\nduration = 0.6\n";
  const Scene sc =
      loadScene(writeScene("meshwall", text), {"scene.stages=[\"run\"]", "particles.ball.count=1",
                                               "particles.ball.positions=[[0.03, 0.02, 0.008]]"});
  BuiltScene b;
  buildScene(sc, b);
  RunOptions o;
  o.out_dir = scratchDir() + "/meshwall_out";
  const RunResult r = runScene(sc, b, o);
  REQUIRE(r.outcome == Outcome::Complete);
  SnapshotInfo info;
  const State s = readSnapshot(o.out_dir + "/final.facet", b.model, info);
  const double m = 1000 * kPi / 6 * 1e-6, R = 0.005;
  CHECK_THAT(s.x[b.particles[0]].z(), WithinAbs(R - m * 9.81 / 1e4, 1e-7));
  CHECK(s.v[b.particles[0]].norm() < 1e-4);
}

TEST_CASE("a 2D scene: discs pour and discharge in the x-z plane only", "[scene]") {
  std::string text = edited("shape = \"sphere\"", "shape = \"disc\"\nthickness = 0.005");
  text = "[scene]\ndimension = 2\n" + text.substr(text.find("seed"));
  const Scene sc = loadScene(writeScene("disc2d", text));
  CHECK(sc.two_d);
  BuiltScene b;
  buildScene(sc, b);
  const RunResult r = runScene(sc, b, RunOptions{});
  INFO(r.message);
  CHECK(r.outcome == Outcome::Complete);
  CHECK(r.discharged == 20);
  // A disc's mass is that of a cylinder, pi r^2 t rho.
  CHECK_THAT(b.total_mass, WithinRel(20 * kPi * 0.005 * 0.005 * 0.005 * 1000, 1e-12));
}

TEST_CASE("a flat bottom keeps dead zones: the flow stops, which is not a blockage", "[scene]") {
  const Scene sc = loadScene(writeScene("flat", edited("half_angle = 30", "half_angle = 90")));
  BuiltScene b;
  buildScene(sc, b);
  const RunResult r = runScene(sc, b, RunOptions{});
  INFO(r.message);
  CHECK(r.outcome == Outcome::Stopped);
  CHECK_FALSE(r.blocked);
  CHECK(r.discharged > 0);
  CHECK(r.discharged < 20);
  CHECK_THAT(r.message, Contains("dead zones"));
}

TEST_CASE("pouring order: random mixes the sets, \"sets\" pours them one after another",
          "[scene]") {
  std::string two = kBase;
  two +=
      "\n[[particles]]\nname = \"big\"\nshape = \"sphere\"\ndiameter = 0.011\ncount = 20\n"
      "material = \"ball\"\n";
  const std::string path = writeScene("order", two);
  for (const char* order : {"random", "sets"}) {
    INFO(order);
    const Scene sc = loadScene(path, {std::string("fill.order=\"") + order + "\""});
    BuiltScene b;
    buildScene(sc, b);
    // Changes of set along the pouring order: 1 for layers; for a random mix of 20 + 20
    // about 20 (fewer than 10 would have odds below 1e-4).
    int changes = 0;
    for (size_t k = 1; k < b.particles.size(); ++k)
      changes += b.set_of[b.particles[k]] != b.set_of[b.particles[k - 1]];
    if (std::string(order) == "sets")
      CHECK(changes == 1);
    else
      CHECK(changes >= 10);
  }
}

TEST_CASE("the steady flow rate is the slope between 20 % and 80 % of what left", "[scene]") {
  // A curve at 0.5 kg/s from t = 0.2 s to 1.8 s, with a slow start and a slow end outside
  // the 20-80 % band: the fit must return the middle's slope, not the mean over the run.
  std::vector<CurvePoint> c;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    double m = 0;
    if (t < 0.2)
      m = 0.05 * t / 0.2;  // 0.05 kg by 0.2 s, below 20 % of the 0.9 kg total
    else if (t < 1.8)
      m = 0.05 + 0.5 * (t - 0.2);  // 0.85 kg by 1.8 s
    else
      m = 0.85 + 0.05 * (t - 1.8) / 0.2;
    c.push_back({t, static_cast<int>(m / 0.005), m, m / 0.9});
  }
  const SteadyFlow f = steadyFlow(c);
  CHECK_THAT(f.mass_rate, WithinRel(0.5, 1e-9));
  CHECK_THAT(f.count_rate, WithinRel(100.0, 0.01));  // 0.005 kg particles, counted whole
  CHECK(steadyFlow({}).mass_rate == 0);
}

TEST_CASE("Bullet's baseline: a ball rests on the gate, and falls freely once it is removed",
          "[scene][baseline]") {
  const Scene sc = loadScene(writeScene("baseline_gate", kBase),
                             {"particles.ball.count=1", "particles.ball.positions=[[0, 0, 0.01]]"});
  BuiltScene b;
  buildScene(sc, b);
  REQUIRE(b.gate >= 0);
  Simulator sim(b.model);
  const int ball = b.particles[0];
  sim.activate(ball, b.model.bodies[ball].x0, b.model.bodies[ball].q0, Vec3::Zero(), Vec3::Zero());
  BulletDynamics bd(b.model, sim.state());
  State st = sim.state();
  const double dt = 1e-3;  // s
  for (int k = 0; k < 300; ++k) bd.step(dt);
  bd.read(st);
  // At rest on the gate's top face (z = 0): at its radius, within Bullet's margins (< 1 mm).
  CHECK_THAT(st.x[ball].z(), WithinAbs(0.005, 1e-3));
  CHECK(st.v[ball].norm() < 1e-3);
  const double z0 = st.x[ball].z();
  bd.remove(b.gate);
  const int n = 100;
  for (int k = 0; k < n; ++k) bd.step(dt);
  bd.read(st);
  // Semi-implicit Euler from rest: the drop after n steps is g dt^2 n (n + 1) / 2.
  CHECK_THAT(z0 - st.x[ball].z(), WithinRel(9.81 * dt * dt * n * (n + 1) / 2, 1e-2));
}

TEST_CASE("facet check warns when polyhedra leave through an orifice of a few diameters",
          "[scene]") {
  const std::string die =
      "particles.ball.shape=\"" + std::string(FACET_SOURCE_DIR) + "/shapes/d6_rounded.obj\"";
  auto describe = [&](const std::vector<std::string>& sets) {
    const Scene sc = loadScene(writeScene("narrow", kBase), sets);
    BuiltScene b;
    buildScene(sc, b);
    return describeScene(sc, b);
  };
  // Cubes sized to an equivalent-volume diameter of 7.5 mm: the 0.04 m orifice is 5.3 of them.
  const std::string narrow = describe({die, "particles.ball.diameter=0.0075"});
  CHECK_THAT(narrow, Contains("is 5.3 equivalent diameters of the largest polyhedron"));
  // Twice the orifice (10.6 diameters), or spheres through the narrow one: no warning.
  CHECK_THAT(describe({die, "particles.ball.diameter=0.0075", "hopper.orifice=0.08"}),
             !Contains("equivalent diameters"));
  CHECK_THAT(describe({}), !Contains("equivalent diameters"));
}

TEST_CASE("fill and settle at their own steps per contact; the discharge at the scene's",
          "[scene]") {
  std::string text = edited("rate = 2000", "rate = 2000\nsteps_per_contact = 20");
  text.replace(text.find("max_time = 1.0"), 14, "max_time = 1.0\nsteps_per_contact = 25");
  const Scene sc = loadScene(writeScene("stage_dt", text));
  BuiltScene b;
  buildScene(sc, b);
  const double dt = b.model.options.dt;  // the scene's: contact time / 50
  const double tc = b.model.stability().contact_time;
  RunOptions o;
  const RunResult r = runScene(sc, b, o);
  INFO(r.message);
  CHECK(r.outcome == Outcome::Complete);
  CHECK(r.discharged == 20);
  REQUIRE(r.stages.size() == 4);
  // Each stage's step: contact time / n, rounded down to two digits, and its steps fill its
  // simulated time.
  const double expected[] = {b.model.autoTimeStep(20), b.model.autoTimeStep(25), dt, dt};
  for (int k = 0; k < 4; ++k) {
    const StageStat& st = r.stages[k];
    INFO("stage " << stageName(st.stage));
    CHECK(st.dt == expected[k]);
    CHECK(std::abs(st.steps * st.dt - st.sim_time) < 1.01 * st.dt);
  }
  CHECK(r.stages[0].dt > 2.3 * dt);  // 20 against 50 steps per contact, rounded down
  CHECK(r.stages[0].dt <= tc / 20);
  CHECK(r.stages[1].dt <= tc / 25);
  CHECK(r.dt == dt);  // the summary's dt is the measured stages'
  // Above the stability limit a stage's step is refused.
  CHECK_THROWS_WITH(b.model.setTimeStep(1.01 * b.model.stability().dt_critical),
                    Contains("exceeds the stability limit"));
}

TEST_CASE("a change of time step between steps keeps free flight exact", "[scene][integrator]") {
  // Kick-drift-kick is exact for a constant force, and a step ends with x, v and the forces
  // at one time, so changing dt between steps must keep x(t) = x0 + v0 t + g t^2 / 2.
  Model m;
  m.addMaterial(Material{});
  const int s = m.addShape(makeSphere(0.005));
  const int i = m.addParticle(s, 0);
  m.options.dt = 1e-4;
  m.options.allow_unstable = true;  // one particle in flight: no contact to resolve
  m.finalize();
  Simulator sim(m);
  const Vec3 x0(0, 0, 1), v0(0.3, 0, 2);
  sim.setPose(i, x0, Quat::Identity());
  sim.setVelocity(i, v0);
  for (double dt : {1e-4, 3e-4, 7e-5, 2e-4}) {
    m.setTimeStep(dt);
    for (int k = 0; k < 1000; ++k) sim.step();
  }
  const double t = sim.state().time;
  CHECK_THAT(t, WithinRel(1000 * (1e-4 + 3e-4 + 7e-5 + 2e-4), 1e-12));
  const Vec3 exact = x0 + v0 * t + 0.5 * m.options.gravity * t * t;
  CHECK((sim.state().x[i] - exact).norm() < 1e-12);
  CHECK((sim.state().v[i] - (v0 + m.options.gravity * t)).norm() < 1e-12);
}

TEST_CASE("Hertz-Mindlin's time step is set at the scene's fastest impact", "[scene][contact]") {
  // A glass sphere (R = 5 mm) thrown down at 20 m/s from 0.1 mm above a glass floor: the
  // auto step must resolve a 20 m/s impact, whose Hertz contact lasts about half as long as
  // one at 1 m/s (the speed the step assumed before). The scene says the speed it expects
  // (v0 and the fall), the contact time printed is Hertz's at that speed, and the impact at the
  // auto step lasts Hertz's closed form for the wall pair and returns the requested e.
  const char* text = R"([scene]
dt = "auto"
steps_per_contact = 50
stages = ["run"]
gravity = [0, 0, -9.81]

[[material]]
name = "glass"
density = 2500
youngs = 6.3e10
poisson = 0.23
restitution = 0.9
friction = 0.3

[[particles]]
name = "ball"
shape = "sphere"
diameter = 0.01
count = 1
material = "glass"
positions = [[0, 0, 0.0051]]
velocity = [0, 0, -20]

[[wall]]
type = "plane"
name = "floor"
point = [0, 0, 0]
normal = [0, 0, 1]
material = "glass"

[run]
duration = 1e-4
)";
  const Scene sc = loadScene(writeScene("hertz_impact", text));
  BuiltScene b;
  buildScene(sc, b);
  // The fall is counted from the centre (0.0051 m), not the bottom: a radius on the safe side.
  const double v = std::sqrt(400 + 2 * 9.81 * 0.0051);
  CHECK_THAT(b.impact_speed, WithinRel(v, 1e-12));
  CHECK_THAT(b.impact_from, Contains("'ball' as placed"));
  // The shortest contact is the sphere pair's (m* = m/2, R* = R/2), Hertz's 2.87 (m*^2 /
  // (R* E*^2 v))^(1/5) with E* = E / (2 (1 - nu^2)).
  const double R = 0.005, mass = 2500 * 4.0 / 3 * kPi * R * R * R;
  const double Es = 6.3e10 / (2 * (1 - 0.23 * 0.23));
  auto hertz = [&](double ms, double Rs, double speed) {
    return 2.87 * std::pow(ms * ms / (Rs * Es * Es * speed), 0.2);
  };
  INFO("contact time " << b.model.stability().contact_time << " s at " << v << " m/s; at 1 m/s "
                       << hertz(mass / 2, R / 2, 1.0));
  CHECK_THAT(b.model.stability().contact_time, WithinRel(hertz(mass / 2, R / 2, v), 1e-9));
  CHECK(b.model.stability().contact_time < 0.6 * hertz(mass / 2, R / 2, 1.0));
  // The impact on the floor at the auto step (m* = m, R* = R): duration within 2 %
  // (the dashpot lengthens it a little, 1 % at e = 0.9) and e within 1 %.
  Simulator sim(b.model);
  const int ball = b.particles[0];
  sim.setPose(ball, Vec3(0, 0, 0.0051), Quat::Identity());
  sim.setVelocity(ball, Vec3(0, 0, -20));
  double t_in = -1, t_out = -1;
  while (t_out < 0 && sim.state().time < 1e-3) {
    sim.step();
    const double z = sim.state().x[ball].z();
    if (t_in < 0 && z < R) t_in = sim.state().time;
    if (t_in >= 0 && z >= R) t_out = sim.state().time;
  }
  REQUIRE(t_out > 0);
  const double e = sim.state().v[ball].z() / std::sqrt(400 + 2 * 9.81 * 1e-4);
  const double tc = hertz(mass, R, v);
  INFO("impact " << t_out - t_in << " s against Hertz's " << tc << " s, e " << e << ", dt "
                 << b.model.options.dt << " s");
  CHECK_THAT(t_out - t_in, WithinRel(tc, 0.02));
  CHECK_THAT(e, WithinRel(0.9, 0.01));
}
