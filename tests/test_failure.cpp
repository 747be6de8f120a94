// Where methods fail (issue 6): time steps past the limit, tunnelling through thin walls,
// fast impacts and the rocking of a face held by one contact point. Each case either gives
// the right answer or stops with a message; none may pass silently.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "contact/restitution.h"
#include "core/simulator.h"
#include "geometry/dice.h"
#include "run/runner.h"

using namespace facet;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {

// A scene written from `text` into the scratch folder, read and built.
struct Loaded {
  Scene scene;
  BuiltScene built;
};
std::unique_ptr<Loaded> loadText(const std::string& name, const std::string& text) {
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/failure";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name + ".toml";
  std::ofstream(path) << text;
  auto l = std::make_unique<Loaded>();
  l->scene = loadScene(path);
  buildScene(l->scene, l->built);
  return l;
}

std::string dropScene() {
  return std::string(FACET_SOURCE_DIR) + "/scenes/calibration_drop_sphere.toml";
}

// A scene of rounded d6 with the study's material: `scene` goes under [scene] (after the
// stages) or before the tables, `particles` into the [[particles]] table, `rest` after it
// (walls, [run]).
std::string dieScene(const std::string& scene, const std::string& particles,
                     const std::string& rest) {
  return "[scene]\nstages = [\"run\"]\n" + scene +
         "[[material]]\nname = \"d6\"\ndensity = 1170\nkn = 5e4\nrestitution = 0.54\n"
         "friction = 0.28\n[[particles]]\nshape = \"" +
         std::string(FACET_SOURCE_DIR) + "/shapes/d6_rounded.obj\"\nmaterial = \"d6\"\n" +
         particles + rest;
}

const char* kFloor = "[[wall]]\ntype = \"plane\"\nmaterial = \"d6\"\n";

}  // namespace

TEST_CASE("time steps past the limit: safe up to the predicted limit, stopped when it blows up",
          "[failure]") {
  const Scene sc = loadScene(dropScene());
  BuiltScene b;
  buildScene(sc, b);
  const double dtc = b.model.stability().dt_critical;
  auto at = [&](double k) {
    const Scene s2 = loadScene(
        dropScene(), {"scene.dt=" + std::to_string(k * dtc), "method.allow_unstable=true"});
    BuiltScene b2;
    buildScene(s2, b2);
    return runScene(s2, b2, RunOptions{});
  };
  // Up to the predicted limit the run is stable (the limit counts the tangential spring, so
  // the normal oscillation alone is stable to about 2.5 times it).
  for (double k : {0.5, 1.0}) {
    INFO("dt = " << k << " x the limit");
    const RunResult r = at(k);
    CHECK(r.outcome == Outcome::Complete);
    CHECK(r.measured.done);
  }
  // Well past it the guard stops the run with the reason.
  const RunResult r = at(5.0);
  CHECK(r.outcome == Outcome::BlowUp);
  CHECK_THAT(r.message, Contains("blow-up at t ="));
  // Without allow_unstable such a step is refused before the run.
  CHECK_THROWS_WITH(
      [&] {
        const Scene s3 = loadScene(dropScene(), {"scene.dt=" + std::to_string(5 * dtc)});
        BuiltScene b3;
        buildScene(s3, b3);
      }(),
      Contains("exceeds the stability limit"));
}

TEST_CASE("tunnelling through a thin wall: the closed-form speed, and the guards that stop it",
          "[failure]") {
  // A sphere (r = 5 mm, 1000 kg/m^3) thrown at a 2 mm wall, no damping or gravity. Soft
  // springs let it through once its overlap v sqrt(m / kn) passes r + t / 2, so at
  // v_pass = (r + t / 2) sqrt(kn / m).
  const double r = 0.005, t = 0.002, kn = 1e3, m = 1000 * 4.0 / 3.0 * kPi * r * r * r;
  const double vpass = (r + 0.5 * t) * std::sqrt(kn / m);
  auto scene = [&](double v, double overlapGuard, double x0 = -0.01) {
    return std::string("[scene]\nstages = [\"run\"]\ngravity = [0, 0, 0]\ndt = 2e-5\n") +
           "[method]\nmax_overlap_fraction = " + std::to_string(overlapGuard) +
           "\n[[material]]\nname = \"m\"\ndensity = 1000\nkn = 1e3\nkt_over_kn = 0\n"
           "restitution = 1\nfriction = 0\n"
           "[[particles]]\nshape = \"sphere\"\ndiameter = 0.01\nmaterial = \"m\"\n"
           "positions = [[" +
           std::to_string(x0) + ", 0, 0]]\nvelocity = [" + std::to_string(v) +
           ", 0, 0]\n"
           "[[wall]]\ntype = \"box\"\ncenter = [0, 0, 0]\nhalf_extents = [0.001, 0.05, 0.05]\n"
           "material = \"m\"\n[run]\nduration = 0.02\n";
  };
  auto finalX = [&](const std::string& name, double v, double guard, RunResult* out,
                    double x0 = -0.01) {
    const auto l = loadText(name, scene(v, guard, x0));
    const Scene& sc = l->scene;
    BuiltScene& b = l->built;
    RunOptions o;
    double x = 0;
    Probe probe(0.0199, [&](const Model&, const State& st) { x = st.x[b.particles[0]].x(); });
    o.observers.push_back(&probe);
    *out = runScene(sc, b, o);
    return x;
  };
  RunResult res;
  // Overlap guard off (overlaps up to 20 times the wall's size allowed): below v_pass it
  // bounces back, above it comes out on the far side.
  CHECK(finalX("slow", 0.9 * vpass, 20, &res) < -0.005);
  CHECK(res.outcome == Outcome::Complete);
  CHECK(finalX("fast", 1.1 * vpass, 20, &res) > 0.005);
  CHECK(res.outcome == Outcome::Complete);  // the failure: nothing said
  // With the default overlap guard (20 % of the particle's size, here 1 mm of the sphere's
  // 5 mm radius, against a pass at 6 mm) the same throw is stopped.
  finalX("guarded", 1.1 * vpass, 0.2, &res);
  CHECK(res.outcome == Outcome::BlowUp);
  CHECK_THAT(res.message, Contains("overlap"));
  // Faster than (2 r + t) / dt it would jump the wall between two steps with no contact at
  // all; the step guard stops it first.
  finalX("jump", 1.2 * (2 * r + t) / 2e-5, 20, &res, -0.007);
  CHECK(res.outcome == Outcome::BlowUp);
  CHECK_THAT(res.message, Contains("pass through a wall unseen"));
}

TEST_CASE("a soft sphere pressed deep into a thin gate rebounds: the guard is the particle's",
          "[failure]") {
  // The seed study's gumball (2 cm, 1340 kg/m^3, kn = 5e4 N/m, e = 0.59) thrown at 5 m/s at a
  // 1 cm thick box wall, as a sphere of its pour meets the gate. The linear spring-dashpot's
  // deepest overlap is (v / w_n) exp(-z / sqrt(1 - z^2) atan(sqrt(1 - z^2) / z)), z the
  // damping ratio of e for the dashpot that never pulls (contact/restitution.h): 1.29 mm, past a
  // fifth of the wall's 5 mm half-thickness (the guard until 2026-12-24, which stopped one run of
  // 540 in the spheres' critical-orifice grid as a blow-up) and far from the 15 mm at which the
  // sphere would pass through.
  const double r = 0.01, m = 1340 * 4.0 / 3.0 * kPi * r * r * r, kn = 5e4, e = 0.59, v = 5;
  const double z = linearDampingRatio(e);
  const double s = std::sqrt(1 - z * z);
  const double deepest = v / std::sqrt(kn / m) * std::exp(-z / s * std::atan(s / z));
  const double face = -0.005;  // the wall's near face (m)
  const std::string text =
      "[scene]\nstages = [\"run\"]\ngravity = [0, 0, 0]\ndt = 1e-5\n"
      "[[material]]\nname = \"m\"\ndensity = 1340\nkn = 5e4\nkt_over_kn = 0\n"
      "restitution = 0.59\nfriction = 0\n"
      "[[particles]]\nshape = \"sphere\"\ndiameter = 0.02\nmaterial = \"m\"\n"
      "positions = [[-0.0155, 0, 0]]\nvelocity = [5, 0, 0]\n"
      "[[wall]]\ntype = \"box\"\ncenter = [0, 0, 0]\nhalf_extents = [0.005, 0.05, 0.05]\n"
      "material = \"m\"\n[run]\nduration = 0.004\n";
  const auto l = loadText("soft_gate", text);
  double depth = 0, vx = 0;
  Probe probe(0, [&](const Model&, const State& st) {
    const int i = l->built.particles[0];
    depth = std::max(depth, st.x[i].x() + r - face);
    vx = st.v[i].x();
  });
  RunOptions o;
  o.observers.push_back(&probe);
  const RunResult res = runScene(l->scene, l->built, o);
  INFO(res.message);
  REQUIRE(res.outcome == Outcome::Complete);
  CHECK(deepest > 0.2 * 0.005);                  // the old guard's limit
  CHECK_THAT(depth, WithinRel(deepest, 0.005));  // 1e-5 measured
  CHECK_THAT(-vx, WithinRel(e * v, 0.01));       // rebounds with the input restitution
}

TEST_CASE("a rounded die thrown at a wall: the rebound is right or the run stops", "[failure]") {
  // A d6 falling flat onto a floor at increasing speeds: each run rebounds upward with at
  // most the input restitution's share of its speed (no energy from nowhere), or stops on a
  // guard with a message.
  int rebounds = 0, stops = 0;
  for (double v : {1.0, 5.0, 20.0, 60.0}) {
    INFO("impact at " << v << " m/s");
    const std::string text =
        dieScene("gravity = [0, 0, 0]\n",
                 "positions = [[0, 0, 0.0085]]\nvelocity = [0, 0, -" + std::to_string(v) + "]\n",
                 std::string(kFloor) + "[run]\nduration = 0.01\n");
    const auto l = loadText("throw", text);
    double vz = 0;  // the die's vertical speed at the end (m/s)
    Probe probe(0, [&](const Model&, const State& st) { vz = st.v[l->built.particles[0]].z(); });
    RunOptions o;
    o.observers.push_back(&probe);
    const RunResult r = runScene(l->scene, l->built, o);
    if (r.outcome == Outcome::Complete) {
      ++rebounds;
      // Without gravity it leaves the floor upwards at no more than e = 0.54 of its speed
      // (a face-on impact returns about that; an edge-first one less).
      INFO("rebound " << vz << " m/s");
      CHECK(vz > 0.2 * v);
      CHECK(vz < 1.02 * 0.54 * v);
    } else {
      ++stops;
      CHECK(r.outcome == Outcome::BlowUp);
      CHECK_THAT(r.message, Contains("overlap") || Contains("energy") || Contains("cores"));
    }
  }
  CHECK(rebounds >= 1);  // the slow throws are fine
  CHECK(stops >= 1);     // and the fastest is caught: 60 m/s overlaps far past the rounding
}

TEST_CASE("a die at rest held by one contact point rocks; with its patch it stays still",
          "[failure]") {
  // A rounded d6 placed on a floor on its face. With the full patch (4 corners) it settles
  // and stays; with one point per pair (the deepest corner) the support jumps from corner to
  // corner and the die keeps rocking: a cheap model's failure, measured as spin.
  auto spin = [&](const char* points) {
    const std::string text = dieScene(
        std::string("[method]\ncontact_points = \"") + points + "\"\n",
        "positions = [[0, 0, 0.00786]]\n", std::string(kFloor) + "[run]\nduration = 1.0\n");
    const auto l = loadText("rock", text);
    const Scene& sc = l->scene;
    BuiltScene& b = l->built;
    RunOptions o;
    double worst = 0;  // largest angular speed over the last half second (rad/s)
    Probe probe(0.01, [&](const Model&, const State& st) {
      if (st.time > 0.5) worst = std::max(worst, st.w[b.particles[0]].norm());
    });
    o.observers.push_back(&probe);
    const RunResult r = runScene(sc, b, o);
    REQUIRE(r.outcome == Outcome::Complete);
    return worst;
  };
  const double patch = spin("patch"), single = spin("deepest");
  INFO("largest spin after 0.5 s: patch " << patch << " rad/s, one point " << single << " rad/s");
  CHECK(patch < 1e-6);   // measured: 0 (the four corners balance exactly)
  CHECK(single > 1e-4);  // measured: 2.5e-3 rad/s, still rocking after 1 s
}

TEST_CASE("a stack at rest: no creep and no energy drift over a long settle", "[failure]") {
  // Three rounded d6 stacked face on face on a floor, left for 2 s. Static friction and the
  // patch hold them: the top die's position changes by under a micrometre after the first
  // 0.2 s, and the kinetic energy stays at round-off (no pumping from the contact law).
  const double h = 2 * 0.00785;  // the die's height across faces (m)
  std::string pos;
  for (int k = 0; k < 3; ++k)
    pos += (k ? ", " : "") + std::string("[0, 0, ") +
           std::to_string(0.5 * h + k * h + 2e-6 * (k + 1)) + "]";
  const std::string text = dieScene("", "count = 3\npositions = [" + pos + "]\n",
                                    std::string(kFloor) + "[run]\nduration = 2.0\n");
  const auto l = loadText("stack", text);
  const Scene& sc = l->scene;
  BuiltScene& b = l->built;
  RunOptions o;
  Vec3 at02 = Vec3::Zero(), last = Vec3::Zero();
  double keMax = 0;
  Probe probe(0.01, [&](const Model& model, const State& st) {
    const Vec3 x = st.x[b.particles[2]];
    if (std::abs(st.time - 0.2) < 0.005) at02 = x;
    if (st.time > 0.2) keMax = std::max(keMax, kineticEnergy(model, st));
    last = x;
  });
  o.observers.push_back(&probe);
  const RunResult r = runScene(sc, b, o);
  REQUIRE(r.outcome == Outcome::Complete);
  INFO("top die moved " << (last - at02).norm() << " m after 0.2 s; largest kinetic energy "
                        << keMax << " J");
  CHECK((last - at02).norm() < 1e-6);
  CHECK(keMax < 1e-12);
  // It rests at the height the springs give: 2.5 die heights less the compressions of the
  // three face patches under 3, 2 and 1 dice' weight. A square patch pushes with its 4
  // corners' stiffness (patch.h), so together they compress by 6 m g / (4 kn), 1.3e-6 m.
  const Body& body = b.model.bodies[b.particles[2]];
  const Shape& die = b.model.shapes[body.shape];
  double top = -1;
  for (const Vec3& v : die.core.verts()) top = std::max(top, v.z());
  const double height = 2 * (top + die.sweep_radius);                      // across faces (m)
  const double kn = b.model.pairs().get(body.material, body.material).kn;  // (N/m)
  const double squeeze = 6 * body.mass * b.model.options.gravity.norm() / (4 * kn);  // (m)
  INFO("top die " << 2.5 * height - last.z() << " m below 2.5 die heights; closed form " << squeeze
                  << " m");
  CHECK(std::abs((2.5 * height - last.z()) - squeeze) < 0.01 * squeeze);
}

TEST_CASE("a tetrahedron landing on a vertex: no energy from the point contact", "[failure]") {
  // A d4 dropped from 10 cm with one vertex straight down (the body frame of the regular
  // tetrahedron is the file's: vertex (1, 1, 1) / sqrt(3) turned onto -z). Rounded, the
  // vertex is a sphere on a plane; sharp, it is a point driven into the plane. Each must
  // rebound lower than it fell (no energy from the contact) or stop on a guard with the reason.
  auto drop = [&](const std::string& file, double* apex) {
    const std::string text =
        "[scene]\nstages = [\"run\"]\n[[material]]\nname = \"d4\"\ndensity = 2190\nkn = 5e4\n"
        "restitution = 0.54\nfriction = 0.28\n[[particles]]\nshape = \"" +
        std::string(FACET_SOURCE_DIR) + "/shapes/" + file +
        "\"\nmaterial = \"d4\"\n"
        "positions = [[0, 0, 0.1]]\nrotation = [-1, 1, 0, 125.26438968]\n"
        "[[wall]]\ntype = \"plane\"\nmaterial = \"d4\"\n[run]\nduration = 0.6\n";
    const auto l = loadText("d4_" + file, text);
    const Scene& sc = l->scene;
    BuiltScene& b = l->built;
    // The lowest point starts 0.1 m minus its depth below the centre above the floor.
    RunOptions o;
    bool bounced = false;
    *apex = -1;
    Probe probe(1e-4, [&](const Model&, const State& st) {
      const double vz = st.v[b.particles[0]].z(), z = st.x[b.particles[0]].z();
      if (vz > 0) bounced = true;
      if (bounced) *apex = std::max(*apex, z);
    });
    o.observers.push_back(&probe);
    return runScene(sc, b, o);
  };
  double apex = 0;
  const RunResult rounded = drop("d4_rounded.obj", &apex);
  REQUIRE(rounded.outcome == Outcome::Complete);
  CHECK(apex < 0.1);  // rebounds lower than it started
  CHECK(apex > 0.0);
  const RunResult sharp = drop("d4.obj", &apex);
  INFO(sharp.message);
  if (sharp.outcome == Outcome::Complete) {
    CHECK(apex < 0.1);
    CHECK(apex > 0.0);  // it did bounce (the apex starts at -1)
  } else {
    CHECK(sharp.outcome == Outcome::BlowUp);
    CHECK_THAT(sharp.message, Contains("blow-up at t ="));
  }
}

TEST_CASE("a die thrown at a thin wall never passes through unseen", "[failure]") {
  // A rounded d6 thrown face-first at a 2 mm thick box wall at 1 to 100 m/s, no gravity:
  // each throw either bounces back to the side it came from or stops on a guard.
  for (double v : {1.0, 5.0, 20.0, 100.0}) {
    INFO("thrown at " << v << " m/s");
    const std::string text = dieScene(
        "gravity = [0, 0, 0]\n",
        "positions = [[-0.012, 0, 0]]\nvelocity = [" + std::to_string(v) + ", 0, 0]\n",
        "[[wall]]\ntype = \"box\"\ncenter = [0, 0, 0]\nhalf_extents = [0.001, 0.05, 0.05]\n"
        "material = \"d6\"\n[run]\nduration = 0.02\n");
    const auto l = loadText("thin_wall", text);
    const Scene& sc = l->scene;
    BuiltScene& b = l->built;
    RunOptions o;
    double x = 0;
    Probe probe(1e-4, [&](const Model&, const State& st) { x = st.x[b.particles[0]].x(); });
    o.observers.push_back(&probe);
    const RunResult r = runScene(sc, b, o);
    if (r.outcome == Outcome::Complete) {
      CHECK(x < 0);  // bounced back
    } else {
      CHECK(r.outcome == Outcome::BlowUp);
      CHECK_THAT(r.message, Contains("overlap") || Contains("unseen") || Contains("cores"));
    }
  }
}
