// Small versions of the study scenes against what the physics says, not against numbers of
// a previous run (issue 16): the 2D disc hopper of seeds.md study 3 shrunk to 200 discs.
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
