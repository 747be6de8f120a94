// Pinned state hashes: the full state (positions, orientations, velocities, angular momenta,
// active flags and spring history) after a fixed number of steps of three scenes, compared
// with constants kept here. Any change to the physics, to the order of floating-point
// operations or to what a stage does changes them: a commit that changes one must say why.
// Box2D and Jolt pin their determinism the same way.
#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "bench/scenarios.h"
#include "core/simulator.h"
#include "core/state.h"
#include "run/runner.h"

using namespace facet;

namespace {

// Runs a scene file's stages for `duration` (s, rounded to whole steps) and returns the
// state's hash.
uint64_t sceneHash(const std::string& path, double duration, long* active = nullptr,
                   const std::vector<std::string>& sets = {}) {
  const Scene sc = loadScene(path, sets);
  BuiltScene b;
  buildScene(sc, b);
  const long steps = std::lround(duration / b.model.options.dt);
  std::atomic<bool> stop{false};
  uint64_t h = 0;
  long n = 0;
  RunOptions o;
  o.stop = &stop;
  Probe probe(0, [&](const Model&, const State& st) {  // after every step
    if (st.step != steps) return;
    h = stateHash(st);
    for (int i : b.particles) n += st.active[i];
    stop = true;
  });
  o.observers.push_back(&probe);
  const RunResult r = runScene(sc, b, o);
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::Interrupted);
  if (active) *active = n;
  return h;
}

}  // namespace

TEST_CASE("pinned state hash: the main job's first 0.3 s", "[hash]") {
  long active = 0;
  const uint64_t h = sceneHash(FACET_SOURCE_DIR "/scenes/demo.toml", 0.3, &active);
  std::printf("demo hash after 0.3 s: 0x%016llx (%ld dice in)\n",
              static_cast<unsigned long long>(h), active);
  CHECK(active > 100);  // 400 dice/s poured: most of the 161 are in
  CHECK(h == 0xc3f933596d568ce7ull);
}

TEST_CASE("pinned state hash: the main job's dice sharp (the volume law), first 0.6 s", "[hash]") {
  std::vector<std::string> sharp;
  for (const char* d : {"d4", "d6", "d8", "d10", "d20"})
    sharp.push_back(std::string("particles.") + d + ".shape=\"../shapes/" + d + ".obj\"");
  long active = 0;
  const uint64_t h = sceneHash(FACET_SOURCE_DIR "/scenes/demo.toml", 0.6, &active, sharp);
  std::printf("sharp demo hash after 0.6 s: 0x%016llx (%ld dice in)\n",
              static_cast<unsigned long long>(h), active);
  CHECK(active > 150);  // 400 dice/s poured: nearly all of the 161 are in, the first landed
  CHECK(h == 0x6829fae932ffd1d2ull);
}

TEST_CASE("pinned state hash: the dice heap of facet bench heap", "[hash]") {
  Model m;
  const int first = buildDiceHeap(m, 1);
  m.finalize();
  Simulator sim(m);
  placeOnGrid(sim, first, 0.10, 0.10, 0.027, 0.002, 7);
  for (int k = 0; k < 15000; ++k) sim.step();  // 0.15 s: the first layers have landed
  const uint64_t h = stateHash(sim.state());
  std::printf("heap hash after 15000 steps: 0x%016llx, %zu contact points\n",
              static_cast<unsigned long long>(h), sim.contactPoints().size());
  CHECK(sim.contactPoints().size() > 100);
  CHECK(h == 0x066a10feba76bd57ull);
}

TEST_CASE("pinned state hash: a 2D hopper of cohesive discs and pentagons", "[hash]") {
  long active = 0;
  const uint64_t h = sceneHash(FACET_SOURCE_DIR "/tests/data/hash_2d.toml", 0.4, &active);
  std::printf("2D hash after 0.4 s: 0x%016llx (%ld particles in)\n",
              static_cast<unsigned long long>(h), active);
  CHECK(active > 40);
  CHECK(h == 0x5baaf596bff2c2cbull);
}
