// The point-source vibrator of seeds.md study 2 ([hopper.vibrator]): a stretch of an inclined
// hopper wall that moves in and out along its normal once the gate opens.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/simulator.h"
#include "core/state.h"
#include "scene/scene.h"

using namespace facet;
using Catch::Matchers::Contains;

namespace {

std::string write(const std::string& name, const std::string& text) {
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/vibrator";
  std::filesystem::create_directories(dir);
  const std::string p = dir + "/" + name + ".toml";
  std::ofstream(p) << text;
  return p;
}

// A 2D hopper whose +x wall leans 30 degrees from the horizontal (half_angle 60), with a 4 cm
// vibrator in the middle of it; one rounded square of 1 cm (a disc would roll down). Friction
// 0.8 > tan 30 holds it on the incline.
const char* kScene = R"([scene]
dimension = 2
dt = 2e-5
stages = ["fill", "settle", "open", "run"]

[[material]]
name = "m"
density = 2500            # kg/m^3
kn = 1e4                  # N/m
restitution = 0.5
friction = 0.8

[[particles]]
name = "square"
shape = "SHAPES/polygon4.obj"
rounding = 0.0005         # m
count = 1
material = "m"

[hopper]
width = 0.2               # m
height = 0.3              # m
half_angle = 60           # deg
orifice = 0.04            # m
material = "m"

[hopper.vibrator]
wall = "+x"
height = 0.023            # m
length = 0.04             # m
amplitude = AMPLITUDE     # m
frequency = 20            # Hz

[run]
duration = 0.5            # s
)";

std::string scene(double amplitude, const std::string& wall = "+x") {
  std::string s = kScene;
  s.replace(s.find("AMPLITUDE"), 9, std::to_string(amplitude));
  const std::string plus = "wall = \"+x\"";
  s.replace(s.find(plus), plus.size(), "wall = \"" + wall + "\"");
  s.replace(s.find("SHAPES"), 6, std::string(FACET_SOURCE_DIR) + "/shapes");
  return s;
}

std::string errorOf(const std::string& text) {
  try {
    const Scene sc = loadScene(write("bad", text));
    BuiltScene b;
    buildScene(sc, b);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

struct Shaken {
  double worst_position = 0;  // the vibrator's largest departure from A (1 - cos w t) (m)
  double lift_off = 0;        // share of the vibrating steps with no contact force on the square
};

// The square lands and rests on the vibrator for 0.2 s, then the vibrator runs for 0.3 s (6
// cycles).
Shaken shake(double amplitude, const std::string& wall = "+x") {
  const Scene sc = loadScene(write("vibrator", scene(amplitude, wall)));
  const double side = wall == "+x" ? 1 : -1;
  BuiltScene b;
  buildScene(sc, b);
  REQUIRE(b.vibrator >= 0);
  const double t0 = 0.2, f = sc.hopper.vibrator.frequency, w = 2 * kPi * f;
  const double A = sc.hopper.vibrator.amplitude;   // as read (to_string kept six digits)
  b.model.bodies[b.vibrator].motion.t_start = t0;  // what the open stage does at its time
  const Vec3 x0 = b.model.bodies[b.vibrator].x0;
  const Vec3 n = b.model.bodies[b.vibrator].motion.axis;
  // The middle of the vibrator's face, and the square over it.
  const SliceHopper& h = sc.hopper;
  const double z = h.vibrator.height;
  const Vec3 face(side * h.halfWidthAt(z), 0, z);
  CHECK(std::abs(n.dot(face - x0) - 0.5 * h.wall_thickness) < 1e-12);
  Simulator sim(b.model);
  const int body = b.particles[0];
  // Side down on the incline: the file's square has its sides along x and z; turned 30
  // degrees about -y (+y on the -x wall) its -z side faces down the wall's normal. Placed 0.1
  // mm clear of it.
  const Quat turn(Eigen::AngleAxisd(-side * kPi / 6, Vec3::UnitY()));
  const Quat q = (turn * Quat(b.model.shapes[b.model.bodies[body].shape].input_axes)).normalized();
  const double half = 0.005 / std::sqrt(2.0);  // the sharp square's half side (m)
  sim.activate(body, face + (half + 1e-4) * n, q);
  Shaken s;
  long steps = 0, free = 0;
  while (sim.state().time < 0.5) {
    sim.step();
    const double t = sim.state().time;
    const double expect = t > t0 ? A * (1 - std::cos(w * (t - t0))) : 0.0;
    s.worst_position =
        std::max(s.worst_position, (sim.state().x[b.vibrator] - x0 - expect * n).norm());
    if (t > t0 + 0.5 / f) {  // from the second half cycle on
      ++steps;
      if (sim.contactForce(body).norm() == 0) ++free;
    }
  }
  s.lift_off = static_cast<double>(free) / steps;
  return s;
}

}  // namespace

TEST_CASE("a hopper vibrator moves A (1 - cos 2 pi f t) and throws a square off past 1 g",
          "[scene][vibrator]") {
  // The face's acceleration along its normal is A w^2 cos(w t); in the face's frame the
  // square feels gravity's normal part scaled by 1 + Gamma cos(w t), Gamma = A w^2 / (g cos 30).
  // Below Gamma = 1 - tan 30 / mu = 0.28 it neither slides (friction 0.8 holds gravity's
  // share along the incline) nor tips (the uphill corner keeps a load while
  // (1 - Gamma) cos 30 > sin 30), so it never leaves the face. Past Gamma = 1 it leaves the
  // face for part of every cycle (where cos(w t) < -1 / Gamma) and flies until the face
  // catches it up.
  const double g = 9.81, w = 2 * kPi * 20, gn = g * std::cos(kPi / 6);
  const double calm = 0.2 * gn / (w * w), violent = 3 * gn / (w * w);  // Gamma 0.2 and 3
  const Shaken a = shake(calm);
  const Shaken b = shake(violent);
  const Shaken c = shake(violent, "-x");  // the mirror image on the other wall
  INFO("A = " << calm << " m: lift-off share " << a.lift_off << "; A = " << violent
              << " m: " << b.lift_off << " (+x), " << c.lift_off << " (-x)");
  CHECK(a.worst_position < 1e-12);
  CHECK(b.worst_position < 1e-12);
  CHECK(a.lift_off == 0);
  // At Gamma = 3, cos(w t) < -1/3 over 39 % of the cycle, and the flight lasts longer.
  CHECK(b.lift_off > 0.39);
  CHECK(c.worst_position < 1e-12);
  CHECK(c.lift_off > 0.39);
}

TEST_CASE("bad input: the vibrator must sit on an inclined wall, each mistake named",
          "[scene][vibrator]") {
  const std::string base = scene(0.001);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  CHECK_THAT(errorOf(with("height = 0.023", "height = 0.045")),
             Contains("hopper.vibrator") && Contains("height") && Contains("on the inclined wall"));
  CHECK_THAT(errorOf(with("half_angle = 60", "half_angle = 90")), Contains("flat-bottomed"));
  CHECK_THAT(errorOf(with("wall = \"+x\"", "wall = \"left\"")), Contains("wall"));
  CHECK_THAT(errorOf(with("frequency = 20", "frequency = 0")), Contains("frequency"));
  CHECK_THAT(errorOf(with("frequency = 20", "frequncy = 20")), Contains("frequncy"));
}
