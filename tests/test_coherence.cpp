// The fast paths of the collide stage give the contacts that full enumeration gives: the
// coherent manifold (a slab along the pair's last direction), the pairs skipped while they
// cannot touch yet, and the parallel loops (the same bits on 1 and 2 threads).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "bench/scenarios.h"
#include "collision/exact_manifold.h"
#include "core/parallel.h"
#include "core/simulator.h"
#include "core/state.h"
#include "core/thread_tuner.h"
#include "run/runner.h"

using namespace facet;

namespace {

// Every pair of rounded polyhedra of the simulator's state by full enumeration (every vertex
// against the whole other core, every pair of edges; no broadphase, no slab, no skipping),
// keyed by (a, b) with a < b, points sorted by feature key.
std::map<std::pair<int, int>, std::vector<ContactPoint>> fullEnumeration(const Simulator& sim) {
  const Model& m = sim.model();
  const State& st = sim.state();
  std::vector<PosedPolyhedron> posed(m.bodies.size());
  std::vector<int> poly;
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    const Shape& s = m.shapes[m.bodies[i].shape];
    if (s.type != ShapeType::Polyhedron || !st.active[i]) continue;
    posePolyhedron(s.core, s.sweep_radius, st.q[i], st.x[i], posed[i]);
    posed[i].thin = s.thin;
    poly.push_back(static_cast<int>(i));
  }
  std::map<std::pair<int, int>, std::vector<ContactPoint>> out;
  for (size_t u = 0; u < poly.size(); ++u)
    for (size_t v = u + 1; v < poly.size(); ++v) {
      const int a = poly[u], b = poly[v];
      if (m.bodies[a].mobility != Mobility::Dynamic && m.bodies[b].mobility != Mobility::Dynamic)
        continue;
      // Bounding spheres (they hold the rounded shapes) farther apart than the reach: no
      // point can be within it.
      const double r = m.shapes[m.bodies[a].shape].bounding_radius +
                       m.shapes[m.bodies[b].shape].bounding_radius + m.cohesionReach();
      if ((st.x[a] - st.x[b]).norm() > r) continue;
      std::vector<ContactPoint> pts;
      roundedPairContactsReference(posed[a], posed[b], Vec3::UnitZ(), m.cohesionReach(), pts,
                                   false);
      if (pts.empty()) continue;
      std::sort(pts.begin(), pts.end(),
                [](const ContactPoint& p, const ContactPoint& q) { return p.key < q.key; });
      out[{a, b}] = pts;
    }
  return out;
}

// The bench heap's 322 dice on their grid, each layer thrown down 0.3 m/s faster than the one
// below it: the layers meet within a few thousand steps, in contacts that open, slide and
// close (the hard case for anything that reuses the last step's answer).
int thrownHeap(Model& m, int threads = 0, ManifoldMethod method = ManifoldMethod::Coherent,
               bool tuning = false) {
  const int first = buildDiceHeap(m, 1);
  m.options.threads = threads;
  m.options.thread_tuning = tuning;  // off: every step on `threads`
  m.options.manifold = method;
  m.finalize();
  return first;
}
void throwHeap(Simulator& sim, int first) {
  placeOnGrid(sim, first, 0.10, 0.10, 0.027, 0.002, 7);
  for (int i = first; i < static_cast<int>(sim.model().bodies.size()); ++i) {
    const double layer = std::floor((sim.state().x[i].z() - 0.002) / 0.027);
    sim.setVelocity(i, Vec3(0, 0, -0.3 * (layer + 1)));
  }
}

}  // namespace

TEST_CASE("coherent manifolds and skipped pairs equal full enumeration every step of a heap",
          "[coherence]") {
  Model m;
  const int first = thrownHeap(m);
  REQUIRE(m.options.manifold == ManifoldMethod::Coherent);
  Simulator sim(m);
  throwHeap(sim, first);
  for (int k = 0; k < 2000; ++k) sim.step();
  long compared_pairs = 0, compared_points = 0;
  double worst_point = 0, worst_depth = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.step();
    const auto ref = fullEnumeration(sim);
    std::map<std::pair<int, int>, std::vector<ContactPoint>> got;
    for (const ContactPair& cp : sim.contactPairs()) {
      const Shape& sa = m.shapes[m.bodies[cp.a].shape];
      const Shape& sb = m.shapes[m.bodies[cp.b].shape];
      if (sa.type != ShapeType::Polyhedron || sb.type != ShapeType::Polyhedron) continue;
      std::vector<ContactPoint> pts(sim.contactPoints().begin() + cp.first,
                                    sim.contactPoints().begin() + cp.first + cp.count);
      std::sort(pts.begin(), pts.end(),
                [](const ContactPoint& p, const ContactPoint& q) { return p.key < q.key; });
      got[{cp.a, cp.b}] = pts;
    }
    INFO("step " << sim.state().step);
    REQUIRE(got.size() == ref.size());
    for (const auto& [pair, pts] : ref) {
      INFO("bodies " << pair.first << " and " << pair.second);
      const auto it = got.find(pair);
      REQUIRE(it != got.end());
      REQUIRE(it->second.size() == pts.size());
      for (size_t j = 0; j < pts.size(); ++j) {
        REQUIRE(it->second[j].key == pts[j].key);
        worst_point = std::max(worst_point, (it->second[j].point - pts[j].point).norm());
        worst_depth = std::max(worst_depth, std::abs(it->second[j].depth - pts[j].depth));
        REQUIRE((it->second[j].normal - pts[j].normal).norm() < 1e-12);
      }
      ++compared_pairs;
      compared_points += static_cast<long>(pts.size());
    }
  }
  std::printf(
      "coherence: %ld pairs, %ld points compared over 2000 steps; worst point %.3g m, "
      "depth %.3g m\n",
      compared_pairs, compared_points, worst_point, worst_depth);
  CHECK(worst_point <= 1e-12);
  CHECK(worst_depth <= 1e-12);
  CHECK(compared_pairs > 2000 * 30);  // a heap in contact, not a test of empty lists
}

TEST_CASE("the manifold validation mode finds no difference on a settling heap", "[coherence]") {
  Model m;
  const int first = thrownHeap(m, 0, ManifoldMethod::Validate);
  Simulator sim(m);
  throwHeap(sim, first);
  long pairs = 0;
  for (int k = 0; k < 3000; ++k) {
    REQUIRE_NOTHROW(sim.step());
    pairs += static_cast<long>(sim.contactPairs().size());
  }
  CHECK(pairs > 15000);  // pairs in contact, summed over the steps
}

namespace {

// The state hash after `steps` steps of the main job (scenes/demo.toml) on `threads` threads.
uint64_t demoHash(int threads, long steps) {
  const Scene sc =
      loadScene(FACET_SOURCE_DIR "/scenes/demo.toml",
                {"scene.threads=" + std::to_string(threads), "scene.thread_tuning=false"});
  BuiltScene b;
  buildScene(sc, b);
  REQUIRE(b.model.options.threads == threads);
  std::atomic<bool> stop{false};
  uint64_t h = 0;
  RunOptions o;
  o.stop = &stop;
  Probe probe(0, [&](const Model&, const State& st) {
    if (st.step != steps) return;
    h = stateHash(st);
    stop = true;
  });
  o.observers.push_back(&probe);
  runScene(sc, b, o);
  return h;
}

}  // namespace

TEST_CASE("the main job's state after 0.2 s is the same bits on 1 and 2 threads",
          "[coherence][threads]") {
  const Scene sc = loadScene(FACET_SOURCE_DIR "/scenes/demo.toml");
  BuiltScene b;
  buildScene(sc, b);
  const long steps = std::lround(0.2 / b.model.options.dt);
  const uint64_t one = demoHash(1, steps), two = demoHash(2, steps);
  std::printf("demo hash after 0.2 s: 0x%016llx (1 thread), 0x%016llx (2 threads)\n",
              static_cast<unsigned long long>(one), static_cast<unsigned long long>(two));
  CHECK(one != 0);
  CHECK(one == two);
}

TEST_CASE("a heap in contact is the same bits whatever the thread count (1 to 3)",
          "[coherence][threads]") {
  Simulator::ThreadUse use{};
  auto run = [&](int threads, bool tuning) {
    Model m;
    const int first = thrownHeap(m, threads, ManifoldMethod::Coherent, tuning);
    Simulator sim(m);
    throwHeap(sim, first);
    for (int k = 0; k < 5000; ++k) sim.step();
    use = sim.threadUse();
    return std::make_pair(stateHash(sim.state()), sim.contactPoints().size());
  };
  const auto one = run(1, false), two = run(2, false), three = run(3, false);
  CHECK(one.second > 200);  // contact points in the last step
  CHECK(one.first == two.first);
  CHECK(one.first == three.first);
  // The thread tuner switches between one thread and two within the run: its first cycle's
  // probes are 200 steps on each, and the same bits come out.
  const auto tuned = run(2, true);
  CHECK(tuned.first == one.first);
  CHECK(use.threads == 2);
  CHECK(use.on_one >= 200);
  CHECK(use.on_all >= 200);
  CHECK(use.on_one + use.on_all == 5000);
}

TEST_CASE("the thread tuner runs each cycle on the count its probes found faster", "[threads]") {
  // Probes of 10 steps, cycles of 100; steps take 1 ms on one thread and `all_ms` on four.
  auto cycle = [](ThreadTuner& t, double all_ms, int& first_probe) {
    int on_one = 0;
    for (int k = 0; k < 100; ++k) {
      if (k == 0) first_probe = t.threads();
      on_one += t.threads() == 1;
      t.stepped(t.threads() == 1 ? 1e-3 : all_ms * 1e-3);
    }
    return on_one;
  };
  ThreadTuner t(4, 10, 100);
  REQUIRE(t.active());
  int first = 0;
  CHECK(cycle(t, 0.6, first) == 10);  // four threads faster: only the probe on one
  CHECK(first == 1);
  CHECK(cycle(t, 1.5, first) == 90);  // slower: all but the probe on four
  CHECK(first == 4);                  // the probes' order alternates
  CHECK(cycle(t, 1.0, first) == 90);  // a tie goes to one thread
  CHECK(t.stepsOnOne() == 190);
  CHECK(t.stepsOnAll() == 110);
  CHECK_FALSE(ThreadTuner(1, 10, 100).active());
}

TEST_CASE(
    "parallel blocks cover a loop in order wherever their bounds fall, and the bounds "
    "move towards equal times per block",
    "[threads]") {
  // Items of the second half cost eight times those of the first: equal blocks would keep
  // the first thread waiting for most of each call; equal times put about 72 % of the items
  // in the first block (200 cheap ones and 88 of the dear ones).
  const size_t n = 400;
  auto work = [](size_t i) {
    volatile double x = 0;
    const int turns = i < 200 ? 2000 : 16000;
    for (int k = 0; k < turns; ++k) x = x + 1e-9 * k;
  };
  std::vector<double> share;
  for (int call = 0; call < 12; ++call) {
    std::vector<int> seen(n, 0);
    std::vector<std::pair<size_t, size_t>> range(2, {0, 0});
    int blocks = 0;
    forBlocks(
        2, n,
        [&](size_t begin, size_t end, int k) {
          range[k] = {begin, end};
          for (size_t i = begin; i < end; ++i) ++seen[i], work(i);
        },
        &blocks, &share);
    REQUIRE(blocks == 2);
    CHECK(range[0].first == 0);
    CHECK(range[0].second == range[1].first);
    CHECK(range[1].second == n);
    CHECK(std::count(seen.begin(), seen.end(), 1) == static_cast<long>(n));
  }
  REQUIRE(share.size() == 2);
  CHECK(share[0] + share[1] == Approx(1.0).epsilon(1e-12));
  std::printf("balanced share of the first block: %.3f (equal times: about 0.72)\n", share[0]);
  CHECK(share[0] > 0.6);
  CHECK(share[0] < 0.85);
}

TEST_CASE(
    "a parallel block's exception reaches the caller (the first block's first), and "
    "the threads serve a forked child",
    "[threads]") {
  auto throwing = [](size_t begin, size_t, int k) {
    if (begin > 0 || k == 0) throw std::runtime_error("block " + std::to_string(k));
  };
  try {
    forBlocks(2, 100, throwing);
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "block 0");
  }
  // The pool's workers exist in this process only: a child made by fork() (as Python's
  // multiprocessing makes them) must start its own, not wait for its parent's.
  std::vector<int> seen(64, 0);
  forBlocks(2, seen.size(), [&](size_t b, size_t e, int) {
    for (size_t i = b; i < e; ++i) ++seen[i];
  });
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    std::vector<int> got(64, 0);
    int blocks = 0;
    forBlocks(
        2, got.size(),
        [&](size_t b, size_t e, int) {
          for (size_t i = b; i < e; ++i) ++got[i];
        },
        &blocks);
    _exit(blocks == 2 && std::count(got.begin(), got.end(), 1) == 64 ? 0 : 1);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(std::count(seen.begin(), seen.end(), 1) == 64);
}
