// The packing and flow-pattern measurements of the clogging study (run/packing.h): how dice
// lie, the free surface and the speeds near the walls and the centre line, each against the
// geometry it was set up with.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/simulator.h"
#include "run/packing.h"
#include "scene/scene.h"

using namespace facet;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Bricks of 2 x 2.4 x 2.8 cm (their faces along the body axes) in a 45 cm wide, 60-degree
// slice hopper with a 12 cm orifice; nothing steps, the poses and velocities are set.
struct Rig {
  Scene sc;
  BuiltScene b;
  explicit Rig(int n) {
    sc.hopper.width = 0.45;
    sc.hopper.half_angle_deg = 60;
    sc.hopper.orifice = 0.12;
    sc.hopper.enabled = true;
    sc.particles.push_back(ParticleSet{});
    sc.particles[0].name = "brick";
    Material mat;
    b.model.addMaterial(mat);
    const int s = b.model.addShape(makeBox(Vec3(0.01, 0.012, 0.014), "brick"));
    b.model.shapes[s] = makePolyhedron(b.model.shapes[s].core, 0.0, "brick");
    for (int i = 0; i < n; ++i) {
      b.particles.push_back(b.model.addParticle(s, 0));
      b.set_of.push_back(0);
    }
    b.model.options.dt = 1e-5;
    b.model.options.allow_unstable = true;
    b.model.finalize();
  }
  double d() const {  // the brick's equivalent diameter (m)
    return std::cbrt(6 * 0.02 * 0.024 * 0.028 / kPi);
  }
};

Quat about(const Vec3& axis, double deg) {
  return Quat(Eigen::AngleAxisd(deg * kPi / 180, axis.normalized()));
}

}  // namespace

TEST_CASE("packing: a die lies flat within 10 degrees of a face down, faces the plates within 10",
          "[packing]") {
  // Identity: a face straight down and one to the plates. 30 degrees about x tilts both; 30
  // about y keeps the +-y faces to the plates; 8 about z keeps both (within 10); 12 about
  // z turns the plate faces past 10.
  const struct {
    Quat q;
    bool flat, plates;
  } cases[] = {{Quat::Identity(), true, true},          {about(Vec3::UnitX(), 30), false, false},
               {about(Vec3::UnitY(), 30), false, true}, {about(Vec3::UnitZ(), 8), true, true},
               {about(Vec3::UnitZ(), 12), true, false}, {about(Vec3(1, 1, 0), 9), true, true}};
  Rig rig(6);
  Simulator sim(rig.b.model);
  for (int k = 0; k < 6; ++k)
    sim.activate(rig.b.particles[k], Vec3(-0.2 + 0.08 * k, 0, 0.1), cases[k].q);
  const PackingStats p = measurePacking(rig.sc, rig.b, sim);
  REQUIRE(p.orientation.size() == 1);
  CHECK(p.orientation[0].set == "brick");
  CHECK(p.orientation[0].particles == 6);
  int flat = 0, plates = 0;
  for (const auto& c : cases) flat += c.flat, plates += c.plates;
  CHECK(p.orientation[0].flat == flat);
  CHECK(p.orientation[0].facing_plates == plates);
  // One at a time, so that the counts are not right by compensation.
  for (int k = 0; k < 6; ++k) {
    Simulator one(rig.b.model);
    for (int j = 1; j < 6; ++j) one.deactivate(rig.b.particles[j]);
    one.activate(rig.b.particles[0], Vec3(0, 0, 0.1), cases[k].q);
    const PackingStats q = measurePacking(rig.sc, rig.b, one);
    INFO("case " << k);
    CHECK(q.orientation[0].flat == (cases[k].flat ? 1 : 0));
    CHECK(q.orientation[0].facing_plates == (cases[k].plates ? 1 : 0));
  }
}

TEST_CASE("packing: the free surface is the highest top in each column", "[packing]") {
  Rig rig(3);
  Simulator sim(rig.b.model);
  const double R = rig.b.model.shapes[0].bounding_radius;
  // Two in the leftmost column (-0.225 to -0.225 + w), one at the centre.
  sim.activate(rig.b.particles[0], Vec3(-0.22, 0, 0.10), Quat::Identity());
  sim.activate(rig.b.particles[1], Vec3(-0.21, 0, 0.15), Quat::Identity());
  sim.activate(rig.b.particles[2], Vec3(0.001, 0, 0.12), Quat::Identity());
  const PackingStats p = measurePacking(rig.sc, rig.b, sim);
  const int columns = static_cast<int>(std::floor(0.45 / rig.d()));
  const double w = 0.45 / columns;
  REQUIRE(p.free_surface.size() == 2);
  CHECK_THAT(p.free_surface[0].first, WithinAbs(-0.225 + 0.5 * w, 1e-12));
  CHECK_THAT(p.free_surface[0].second, WithinAbs(0.15 + R, 1e-12));
  const int centre = static_cast<int>(std::floor((0.001 + 0.225) / w));
  CHECK_THAT(p.free_surface[1].first, WithinAbs(-0.225 + (centre + 0.5) * w, 1e-12));
  CHECK_THAT(p.free_surface[1].second, WithinAbs(0.12 + R, 1e-12));
}

TEST_CASE("flow pattern: the speeds in the wall band and the centre band", "[packing]") {
  Rig rig(5);
  Simulator sim(rig.b.model);
  const double d = rig.d(), a = 60 * kPi / 180, B = 0.06;
  // A point at distance `dist` from the right wedge wall's inner face, `along` it from the
  // orifice's edge.
  auto nearWall = [&](double along, double dist) {
    return Vec3(B + along * std::sin(a) - dist * std::cos(a), 0,
                along * std::cos(a) + dist * std::sin(a));
  };
  sim.activate(rig.b.particles[0], nearWall(0.1, 1.0 * d), Quat::Identity(), Vec3(0.1, 0, 0));
  sim.activate(rig.b.particles[1], nearWall(0.15, 0.5 * d), Quat::Identity(), Vec3(0, 0, -0.3));
  sim.activate(rig.b.particles[2], nearWall(0.1, 1.6 * d), Quat::Identity(), Vec3(0, 0, -5));
  sim.activate(rig.b.particles[3], Vec3(0.01, 0, 0.05), Quat::Identity(), Vec3(0, 0, -1.0));
  sim.activate(rig.b.particles[4], Vec3(0, 0, rig.sc.hopper.wedgeHeight() + 0.01), Quat::Identity(),
               Vec3(0, 0, -7));  // above the wedge: in neither band
  const FlowPattern f = measureFlowPattern(rig.sc, rig.b, sim);
  CHECK(f.measured);
  CHECK(f.wall_particles == 2);
  CHECK(f.centre_particles == 1);
  CHECK_THAT(f.wall_speed, WithinRel(0.2, 1e-12));
  CHECK_THAT(f.centre_speed, WithinRel(1.0, 1e-12));
  CHECK_THAT(f.ratio(), WithinRel(0.2, 1e-12));
}

TEST_CASE("resting mass: the pile-up at rest in the hopper and its layer on the bottom walls",
          "[packing]") {
  Rig rig(5);
  const double d = rig.d(), a = 60 * kPi / 180, B = 0.06;
  auto nearWall = [&](double along, double dist) {
    return Vec3(B + along * std::sin(a) - dist * std::cos(a), 0,
                along * std::cos(a) + dist * std::sin(a));
  };
  // At rest: under 5 % of sqrt(g D), D the brick's bounding diameter (0.042 m): 0.032 m/s.
  const double g = rig.b.model.options.gravity.norm();
  const double v_rest = 0.05 * std::sqrt(g * 2 * rig.b.model.shapes[0].bounding_radius);
  std::vector<Vec3> x = {nearWall(0.1, 1.0 * d),   // on the wall, still: both
                         nearWall(0.15, 0.5 * d),  // on the wall, moving: neither
                         -nearWall(0.1, 1.6 * d),  // the left wall, beyond the layer: total only
                         Vec3(0.01, 0, 0.05),      // over the orifice, still: total only
                         Vec3(0.0, 0, -0.01)};     // below the orifice plane: neither
  std::vector<Vec3> v = {Vec3(0.9 * v_rest, 0, 0), Vec3(0, 0, -1.1 * v_rest), Vec3::Zero(),
                         Vec3(0, 0.5 * v_rest, 0), Vec3::Zero()};
  x[2].z() = -x[2].z();  // mirrored in x only
  const auto all = [](int) { return true; };
  const double m = rig.b.model.bodies[rig.b.particles[0]].mass;
  RestingMass r = restingMass(rig.sc, rig.b, meanEquivalentDiameter(rig.b), x, v, all);
  CHECK_THAT(r.total, WithinRel(3 * m, 1e-12));
  CHECK_THAT(r.wall_layer, WithinRel(m, 1e-12));
  // Inactive (discharged) particles are not counted.
  r = restingMass(rig.sc, rig.b, d, x, v, [](int i) { return i != 0; });
  CHECK_THAT(r.total, WithinRel(2 * m, 1e-12));
  CHECK(r.wall_layer == 0);
  // A flat bottom: the layer is the floor's, within 1.5 d of z = 0 beside the orifice.
  rig.sc.hopper.half_angle_deg = 90;
  x = {Vec3(0.1, 0, 1.4 * d), Vec3(-0.1, 0, 1.6 * d), Vec3(0.05, 0, 0.5 * d), Vec3(0.2, 0, 0.5 * d),
       Vec3(0.3, 0, 0.5 * d)};  // over the floor, above the layer, over the hole, floor, outside
  v.assign(5, Vec3::Zero());
  r = restingMass(rig.sc, rig.b, d, x, v, all);
  CHECK_THAT(r.total, WithinRel(5 * m, 1e-12));
  CHECK_THAT(r.wall_layer, WithinRel(2 * m, 1e-12));
  // Without a slice hopper there are no bottom walls to name.
  rig.sc.hopper.enabled = false;
  CHECK(std::isnan(restingMass(rig.sc, rig.b, d, x, v, all).wall_layer));
}
