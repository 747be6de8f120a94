// Checkpoints (run/checkpoint.h): a run interrupted in any stage and resumed, once or many
// times, ends the same as the run that was never stopped, bit for bit: state, curve,
// crossing times, flow rate and the stages' step counts.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/simulator.h"
#include "run/checkpoint.h"
#include "run/runner.h"

using namespace facet;
using Catch::Matchers::Contains;

namespace {

namespace fs = std::filesystem;

const std::string kHopper = std::string(FACET_SOURCE_DIR) + "/tests/data/ensemble_hopper.toml";
const std::string kCone = std::string(FACET_SOURCE_DIR) + "/scenes/cone_hopper_spheres.toml";

struct Ended {
  RunResult r;
  uint64_t hash = 0;  // of the final state
};

// The scene run in pieces: each piece stops (as Ctrl-C would) after the simulator's step
// `stops[k]`, and the next resumes from the checkpoint that the stop wrote. No stops: one
// straight run.
Ended runInPieces(const std::string& path, const std::vector<std::string>& sets,
                  const std::string& name, const std::vector<long>& stops) {
  const std::string out = std::string(FACET_SCRATCH_DIR) + "/checkpoint/" + name;
  fs::remove_all(out);
  const Scene sc = loadScene(path, sets);
  for (size_t piece = 0;; ++piece) {
    BuiltScene b;  // each piece a fresh process would build
    buildScene(sc, b);
    std::atomic<bool> stop{false};
    const long at = piece < stops.size() ? stops[piece] : -1;
    Probe interrupt(0, [&](const Model&, const State& s) {
      if (s.step == at) stop = true;
    });
    RunOptions o;
    o.out_dir = out;
    o.resume = piece > 0;
    o.stop = &stop;
    o.observers = {&interrupt};
    Run run(sc, b, o);
    while (run.runNextStage()) {
    }
    Ended e{run.finish(), stateHash(run.simulator().state())};
    if (piece < stops.size()) {
      INFO("piece " << piece << " to stop after step " << at << ": " << e.r.message);
      REQUIRE(e.r.outcome == Outcome::Interrupted);
      REQUIRE(hasCheckpoint(out));
      continue;
    }
    CHECK_FALSE(fs::exists(checkpointDir(out)));  // gone once the run ended
    return e;
  }
}

// Everything a run reports, compared bit for bit.
void checkSame(const Ended& a, const Ended& b) {
  CHECK(b.hash == a.hash);
  CHECK(outcomeName(b.r.outcome) == std::string(outcomeName(a.r.outcome)));
  CHECK(b.r.message == a.r.message);
  CHECK(b.r.steps == a.r.steps);
  CHECK(b.r.sim_time == a.r.sim_time);
  CHECK(b.r.fill_end == a.r.fill_end);
  CHECK(b.r.settle_end == a.r.settle_end);
  CHECK(b.r.settle_ke == a.r.settle_ke);
  CHECK(b.r.open_time == a.r.open_time);
  CHECK(b.r.packing_height == a.r.packing_height);
  CHECK(b.r.discharged == a.r.discharged);
  CHECK(b.r.flow_rate_mass == a.r.flow_rate_mass);
  CHECK(b.r.flow_rate_passed == a.r.flow_rate_passed);
  CHECK(b.r.first_through == a.r.first_through);
  CHECK(b.r.blocked_at == a.r.blocked_at);
  CHECK(b.r.crossed_at == a.r.crossed_at);
  CHECK(b.r.x_at_open == a.r.x_at_open);
  CHECK(b.r.flow_pattern.measured == a.r.flow_pattern.measured);
  CHECK(b.r.flow_pattern.wall_speed == a.r.flow_pattern.wall_speed);
  REQUIRE(b.r.curve.size() == a.r.curve.size());
  for (size_t k = 0; k < a.r.curve.size(); ++k) {
    CHECK(b.r.curve[k].t == a.r.curve[k].t);
    CHECK(b.r.curve[k].mass == a.r.curve[k].mass);
    CHECK(b.r.curve[k].passed_mass == a.r.curve[k].passed_mass);
  }
  REQUIRE(b.r.stages.size() == a.r.stages.size());
  for (size_t k = 0; k < a.r.stages.size(); ++k) {
    CHECK(b.r.stages[k].steps == a.r.stages[k].steps);
    CHECK(b.r.stages[k].sim_time == a.r.stages[k].sim_time);
  }
}

// The simulator's step that ends each stage of a straight run.
std::vector<long> stageEnds(const RunResult& r) {
  std::vector<long> ends;
  long n = 0;
  for (const StageStat& s : r.stages) ends.push_back(n += s.steps);
  return ends;
}

}  // namespace

TEST_CASE("a run stopped in each stage and resumed each time ends bit for bit as one unbroken",
          "[checkpoint]") {
  // 20 spheres poured into a slice hopper, settled, the gate opened and the hopper emptied.
  const Ended straight = runInPieces(kHopper, {}, "hopper_straight", {});
  REQUIRE(straight.r.outcome == Outcome::Complete);
  REQUIRE(straight.r.stages.size() == 4);  // fill, settle, open, discharge
  const std::vector<long> end = stageEnds(straight.r);
  REQUIRE(end[3] > end[2] + 100);
  // Mid-fill (particles still to pour: the generator and the pour order kept), on the fill's
  // last step (its loop ends on resuming), mid-settle, on the opening's first step, and
  // twice in the discharge (the counter's books and the curve kept).
  const std::vector<long> stops = {end[0] / 2,
                                   end[0],
                                   (end[0] + end[1]) / 2,
                                   end[1] + 1,
                                   (end[2] + end[3]) / 2,
                                   (end[2] + 3 * end[3]) / 4};
  const Ended pieces = runInPieces(kHopper, {}, "hopper_pieces", stops);
  checkSame(straight, pieces);
  CHECK(pieces.r.pieces == 7);
  CHECK(straight.r.pieces == 1);
  CHECK(pieces.r.discharged == 20);
}

TEST_CASE(
    "the conical CAD hopper resumed mid-discharge: mesh walls, rolling springs and the "
    "round gate continue bit for bit",
    "[checkpoint][cone]") {
  // 100 Hertz-Mindlin spheres (G = 1e7 Pa) with rolling friction poured into the meshed cone
  // of scenes/cone_hopper_spheres.toml, settled briefly, then 0.1 s of discharge.
  const std::vector<std::string> sets = {"material.particle.shear_modulus=1e7",
                                         "particles.r3mm.count=20",
                                         "particles.r3_5mm.count=20",
                                         "particles.r4mm.count=20",
                                         "particles.r4_5mm.count=20",
                                         "particles.r5mm.count=20",
                                         "settle.max_time=0.2",
                                         "discharge.max_time=0.1"};
  const Ended straight = runInPieces(kCone, sets, "cone_straight", {});
  REQUIRE(straight.r.stages.size() == 4);
  const std::vector<long> end = stageEnds(straight.r);
  const Ended pieces =
      runInPieces(kCone, sets, "cone_pieces", {(end[0] + end[1]) / 2, (end[2] + end[3]) / 2});
  checkSame(straight, pieces);
  CHECK(pieces.r.pieces == 3);
  CHECK(straight.r.discharged > 0);
}

TEST_CASE("resume refuses a checkpoint of another scene, a broken one, or none", "[checkpoint]") {
  const std::string out = std::string(FACET_SCRATCH_DIR) + "/checkpoint/refused";
  fs::remove_all(out);
  auto attempt = [&](const std::vector<std::string>& sets, bool resume, long stop_at) {
    const Scene sc = loadScene(kHopper, sets);
    BuiltScene b;
    buildScene(sc, b);
    std::atomic<bool> stop{false};
    Probe interrupt(0, [&](const Model&, const State& s) {
      if (s.step == stop_at) stop = true;
    });
    RunOptions o;
    o.out_dir = out;
    o.resume = resume;
    o.stop = &stop;
    o.observers = {&interrupt};
    return runScene(sc, b, o);
  };
  // None yet.
  RunResult r = attempt({}, true, -1);
  CHECK(r.outcome == Outcome::Error);
  CHECK_THAT(r.message, Contains("no checkpoint to resume"));
  // Interrupted in the fill: a checkpoint, and the message says how to go on.
  r = attempt({}, false, 300);
  REQUIRE(r.outcome == Outcome::Interrupted);
  CHECK_THAT(r.message, Contains("--resume"));
  // Another seed, or another physical value, is another run.
  r = attempt({"scene.seed=2"}, true, -1);
  CHECK(r.outcome == Outcome::Error);
  CHECK_THAT(r.message, Contains("another scene") && Contains("seed"));
  r = attempt({"material.ball.friction=0.5"}, true, -1);
  CHECK_THAT(r.message, Contains("another scene"));
  // Threads and outputs are not: this resumes (and stops again at once).
  r = attempt({"scene.threads=1", "output.vtk=false"}, true, 301);
  CHECK(r.outcome == Outcome::Interrupted);
  CHECK(r.pieces == 2);
  // A snapshot that is not the one its progress file names is refused by its hash.
  const std::string dir = checkpointDir(out);
  std::string snap;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".facet") snap = e.path().string();
  REQUIRE(!snap.empty());
  {
    std::ifstream in(snap);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // Its time, a little later.
    const size_t t0 = text.find("\ntime ") + 6;
    REQUIRE(t0 > 6);
    text.replace(t0, text.find(' ', t0) - t0, "0.0123456789");
    std::ofstream(snap) << text;
  }
  r = attempt({}, true, -1);
  CHECK(r.outcome == Outcome::Error);
  CHECK_THAT(r.message, Contains("is not the one") && Contains("hash"));
  // A progress file cut short.
  { std::ofstream(dir + "/progress.json") << "{\"format\": \"facet checkpoint 1\", \"snap"; }
  r = attempt({}, true, -1);
  CHECK_THAT(r.message, Contains("progress.json") && Contains("not a readable checkpoint"));
}
