// Small versions of the study scenes against what the physics says, not against numbers of
// a previous run (issue 16): the 2D disc hopper of seeds.md study 3 shrunk to 200 discs, and
// the cohesive hopper of study 2 to 150 circles.
#include <catch2/catch.hpp>

#include "run/runner.h"
#include "scene/scene.h"

using namespace facet;

namespace {

RunResult discHopper(double orifice, int seed) {
  const Scene sc =
      loadScene(std::string(FACET_SOURCE_DIR) + "/scenes/hopper_2d_discs.toml",
                {"particles.disc.count=200", "hopper.width=0.2", "hopper.height=0.3",
                 "hopper.orifice=" + std::to_string(orifice), "scene.seed=" + std::to_string(seed),
                 "discharge.max_time=5", "output.snapshot_interval=0"});
  BuiltScene b;
  buildScene(sc, b);
  return runScene(sc, b, RunOptions{});
}

}  // namespace

TEST_CASE("2D discs, small hopper: an arch forms at D/d = 2 in most seeds, never at D/d = 10",
          "[scene][study3]") {
  // 200 discs of 10 mm in a 20 cm wide, 30 cm high hopper of half-angle 45 degrees (study 3's
  // discs and contact constants). Two discs span a 2 cm opening: an arch; ten cannot hold
  // over a 10 cm one (2D silos jam rarely beyond D/d of about 5: To, Lai and Pak, Phys. Rev.
  // Lett. 86 (2001) 71).
  int blocked = 0, complete = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    const RunResult narrow = discHopper(0.02, seed);
    INFO("D/d = 2, seed " << seed << ": " << narrow.message);
    blocked += narrow.outcome == Outcome::Blocked;
    const RunResult wide = discHopper(0.10, seed);
    INFO("D/d = 10, seed " << seed << ": " << wide.message);
    complete += wide.outcome == Outcome::Complete;
    CHECK(wide.discharged == 200);
  }
  CHECK(blocked >= 2);
  CHECK(complete == 3);
}

namespace {

// 150 cohesive circles of seeds.md study 2's scaled scene (scenes/hopper_2d_cohesive.toml:
// 1 cm, 5 mm thick, 2500 kg/m^3) in a 15 cm wide, 20 cm high wedge of half-angle 30 degrees
// with a 4 cm orifice, at Bond number bo (the cohesion per contact point over a circle's
// weight); bo = 0 is cohesionless.
RunResult cohesiveCircles(double bo, int seed) {
  const double weight = 2500 * 3.14159265358979 * 0.005 * 0.005 * 0.005 * 9.81;  // (N)
  std::vector<std::string> sets = {
      "particles.polygons.count=0", "particles.circles.count=150",
      "hopper.width=0.15",          "hopper.height=0.2",
      "hopper.orifice=0.04",        "scene.seed=" + std::to_string(seed),
      "discharge.max_time=5",       "output.snapshot_interval=0"};
  if (bo > 0)
    sets.push_back("material.grain.cohesion_force=" + std::to_string(bo * weight));
  else
    sets.insert(sets.end(),
                {"material.grain.cohesion_force=0", "material.grain.cohesion_distance=0"});
  const Scene sc =
      loadScene(std::string(FACET_SOURCE_DIR) + "/scenes/hopper_2d_cohesive.toml", sets);
  BuiltScene b;
  buildScene(sc, b);
  return runScene(sc, b, RunOptions{});
}

}  // namespace

TEST_CASE("2D cohesive circles, small hopper: cohesion holds an arch that gravity alone cannot",
          "[scene][study2]") {
  // Through D = 4 d, cohesionless circles always pass (arches of discs are rare beyond about
  // 3 d; the study-3 test above). A bridge of cohesive circles over D carries its own weight,
  // about D / d particles' worth, on contacts that each hold up to F_c = Bo m g, so it
  // stands where Bo is well above D / d: at Bo = 12 = 3 D / d most seeds arch. (Measured
  // while choosing these: Bo 3, no arch in 3 seeds; Bo 5, 2 of 3; Bo 12, 4 of 4.) Circles
  // that hang under a cohesive arch must not hold the blockage clock (discharge_counter.cpp):
  // when they did, two of these three seeds ran to the time limit with nothing out.
  int complete = 0, arched = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    const RunResult dry = cohesiveCircles(0, seed);
    INFO("Bo 0, seed " << seed << ": " << dry.message);
    complete += dry.outcome == Outcome::Complete;
    const RunResult wet = cohesiveCircles(12, seed);
    INFO("Bo 12, seed " << seed << ": " << wet.message);
    arched += wet.outcome == Outcome::Blocked;
  }
  CHECK(complete == 3);
  CHECK(arched >= 2);
}
