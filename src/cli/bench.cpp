#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bullet_dynamics.h"
#include "bench/scenarios.h"
#include "bench/tessellations.h"
#include "cli/commands.h"
#include "collision/overlap.h"
#include "core/simulator.h"
#include "core/state.h"
#include "core/threads.h"
#include "geometry/dice.h"
#include "io/snapshot.h"
#include "run/discharge_counter.h"
#include "run/runner.h"
#include "run/settle.h"

namespace facet::cli {
namespace {

// The step's profile by stage, in the names of core/profile.h.
void report(const char* what, const Simulator& sim, int contacts) {
  const Profile& t = sim.profile();
  const double n = static_cast<double>(t.steps);
  auto ms = [&](double s) { return 1e3 * s / n; };
  std::printf("%s: %ld steps, %d contact points in the last step, dt = %g s\n", what, t.steps,
              contacts, sim.model().options.dt);
  for (int k = 0; k < kStageCount; ++k)
    std::printf("  %-15s %8.4f ms/step\n", stageName(static_cast<Stage>(k)), ms(t.seconds[k]));
  std::printf("  %-15s %8.4f ms/step\n", "whole step", ms(t.total()));
  std::printf("  ratio of whole step to collision detection: %.3f\n", t.total() / t.detection());
}

}  // namespace

// The step's profile as a table row per stage: ms per step and share of the step.
void profileTable(const Profile& t) {
  const double n = static_cast<double>(std::max(1L, t.steps));
  for (int k = 0; k < kStageCount; ++k)
    std::printf("    %-15s %9.4f ms/step %6.1f %%\n", stageName(static_cast<Stage>(k)),
                1e3 * t.seconds[k] / n, 100 * t.seconds[k] / t.total());
  std::printf("    %-15s %9.4f ms/step\n", "whole step", 1e3 * t.total() / n);
}

long peakMemoryKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// The full 60-degree slice-hopper scene of 322 dice, then today's method against the first
// implementation on the same settled packing: the same steps of discharge from it with the
// exhaustive manifold on one thread, the coherent one on one thread and on every thread,
// each timed, and their state hashes (the same bits: the same answers).
int benchHopper(const BenchHopperArgs& args) {
  const std::string& dice = args.scene;
  const std::string& from = args.from;
  const std::vector<std::string>& sets = args.sets;
  const double compare = args.compare;
  if (!std::ifstream(dice))
    throw std::runtime_error(dice +
                             ": no such scene file (run from the repository's top folder, or "
                             "give --scene)");
  if (!(compare > 0)) throw std::runtime_error("--compare: expected a duration in s above 0");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const Scene sc = loadScene(dice, sets);
  BuiltScene b;
  buildScene(sc, b);
  if (b.gate < 0) throw std::runtime_error(dice + ": the benchmark needs a hopper with a gate");
  const int cores = availableThreads();
  State settled;
  if (from.empty()) {
    std::printf("facet bench hopper: %s, %zu particles, dt = %.3g s, %d thread(s)\n", dice.c_str(),
                b.particles.size(), b.model.options.dt, resolveThreads(b.model.options.threads));
    RunOptions o;
    o.profile = true;
    uint64_t last_hash = 0;  // the state after the last stage completed: the same bits
    const char* last_stage = "none";
    o.stage_done = [&](StageKind k, const State& st) {
      if (k == StageKind::Settle) settled = st;
      last_hash = stateHash(st);
      last_stage = stageName(k);
    };
    const RunResult r = runScene(sc, b, o);
    if (!r.ran()) throw std::runtime_error(dice + ": " + outcomeName(r.outcome) + ": " + r.message);
    std::printf("the whole scene: %s; %.4g kg/s; state hash after %s %016llx\n", r.message.c_str(),
                r.flow_rate_mass, last_stage, static_cast<unsigned long long>(last_hash));
    // The thread tuner's choice (core/thread_tuner.h): the share of each stage's steps it ran
    // on one thread, the rest on every thread.
    std::printf("  %-10s %9s %10s %10s %12s %14s\n", "stage", "steps", "sim (s)", "wall (s)",
                "ms/step", "on 1 thread");
    long steps = 0;
    double wall = 0, sim = 0;
    Profile all;
    const auto oneThread = [](const Profile& p) {
      return p.steps > 0 ? 100.0 * static_cast<double>(p.steps_on_one_thread) / p.steps : 0.0;
    };
    for (const StageStat& st : r.stages) {
      std::printf("  %-10s %9ld %10.4f %10.2f %12.4f %13.0f%%\n", stageName(st.stage), st.steps,
                  st.sim_time, st.wall_time, st.steps > 0 ? 1e3 * st.wall_time / st.steps : 0.0,
                  oneThread(st.profile));
      steps += st.steps, wall += st.wall_time, sim += st.sim_time;
      all += st.profile;
    }
    std::printf("  %-10s %9ld %10.4f %10.2f %12.4f %13.0f%%\n", "whole", steps, sim, wall,
                1e3 * wall / std::max(1L, steps), oneThread(all));
    std::printf("  the step by stage, over the whole run:\n");
    profileTable(all);
    std::printf("  peak memory (resident): %.1f MB\n", peakMemoryKb() / 1024.0);
    if (settled.x.empty()) throw std::runtime_error(dice + ": the run did not settle");
  } else {
    SnapshotInfo info;
    settled = readSnapshot(from, b.model, info);
    if (info.stage_done != stageName(StageKind::Settle))
      throw std::runtime_error(from + ": expected a snapshot taken after settling");
  }

  // The same packing, the gate removed, `compare` seconds of discharge by each method.
  const long steps = std::lround(compare / b.model.options.dt);
  struct Method {
    const char* name;
    ManifoldMethod manifold;
    int threads;
  };
  const Method methods[] = {
      {"first implementation (exhaustive manifold)", ManifoldMethod::Exhaustive, 1},
      {"coherent manifold, skipped pairs", ManifoldMethod::Coherent, 1},
      {"coherent manifold, skipped pairs", ManifoldMethod::Coherent, cores}};
  std::printf("\n%ld steps (%.3g s) of discharge from the settled packing, by method:\n", steps,
              compare);
  double base = 0;
  uint64_t baseHash = 0;
  for (const Method& m : methods) {
    if (&m == &methods[2] && cores == 1) break;
    Model model = b.model;
    model.options.manifold = m.manifold;
    model.options.threads = m.threads;
    model.options.thread_tuning = false;  // each method on its own thread count
    Simulator sim(model);
    sim.restore(settled);
    sim.deactivate(b.gate);
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) sim.step();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const uint64_t h = stateHash(sim.state());
    if (&m == &methods[0]) base = wall, baseHash = h;
    std::printf("  %-44s %d thread(s): %8.4f ms/step, state hash %016llx%s\n", m.name, m.threads,
                1e3 * wall / steps, static_cast<unsigned long long>(h),
                h == baseHash ? "" : " (DIFFERS from the first)");
    if (&m != &methods[0])
      std::printf("    speedup over the first implementation: %.2f\n", base / wall);
    const CollideCounts& c = sim.counts();
    const double n = static_cast<double>(std::max(1L, c.steps));
    const double computed = static_cast<double>(c.manifold_pairs - c.skipped_pairs);
    std::printf(
        "    per step: %.0f candidate pairs, %.0f polyhedron pairs close (%.0f skipped, %.0f "
        "with a valid edge shortlist), %.0f pairs in contact, %.0f contact points\n",
        c.candidate_pairs / n, c.manifold_pairs / n, c.skipped_pairs / n, c.reused_lists / n,
        c.contact_pairs / n, c.contact_points / n);
    std::printf(
        "    manifold %.2f us per pair computed; contact laws %.2f us per pair in contact\n",
        1e6 * sim.profile()[Stage::Manifold] / std::max(1.0, computed),
        1e6 * sim.profile()[Stage::ContactForces] / std::max(1.0, double(c.contact_pairs)));
    std::printf("    the step by stage:\n");
    profileTable(sim.profile());
  }
  return 0;
}

struct RestNumbers {
  double max_creep = 0, mean_creep = 0;  // (m)
  double ke_per_particle = 0;            // (J)
};

// Between two states of the same pile: how far its particles moved (m), and the kinetic
// energy per particle at the later one (J).
RestNumbers restNumbers(const BuiltScene& b, const State& start, const State& now) {
  RestNumbers r;
  int n = 0;
  for (int i : b.particles) {
    if (!start.active[i]) continue;
    const double d = (now.x[i] - start.x[i]).norm();
    r.max_creep = std::max(r.max_creep, d);
    r.mean_creep += d;
    r.ke_per_particle += kineticEnergy(b.model, now, i);
    ++n;
  }
  if (n > 0) r.mean_creep /= n, r.ke_per_particle /= n;
  return r;
}

// Bullet's own dynamics on a settled pile in a hopper, against facet from the same packing
// (a snapshot taken after settling): first the pile at rest with the gate closed for `rest`
// seconds (creep and kinetic energy), then, from the packing again, the gate removed and
// the discharge run as facet's discharge stage runs it (exit depth, blockage clock, steady
// flow between 20 % and 80 %).
int benchBaselineHopper(const std::string& path, const std::vector<std::string>& sets,
                        const Scene& sc, BuiltScene& b, const std::string& from,
                        const std::vector<double>& dts, double rest) {
  SnapshotInfo info;
  const State start = readSnapshot(from, b.model, info);
  if (info.stage_done != stageName(StageKind::Settle))
    throw std::runtime_error(
        from + ": expected a snapshot taken after settling (its last stage is '" +
        (info.stage_done.empty() ? std::string("none") : info.stage_done) + "')");
  int inside = 0;
  for (int i : b.particles) inside += start.active[i] ? 1 : 0;
  std::printf("facet bench baseline: %s from %s (%d particles settled, gate closed)\n",
              sc.name.c_str(), from.c_str(), inside);
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };

  std::printf("\nthe pile at rest for %.3g s (gate closed; it starts with %.3e J per particle):\n",
              rest, restNumbers(b, start, start).ke_per_particle);
  std::printf("  %-30s %10s %8s %15s %15s %15s %16s %9s\n", "method", "dt (s)", "steps",
              "mean creep (m)", "2nd half: mean", "2nd half: max", "KE/particle (J)", "wall (s)");
  // Creep over the whole rest (residual settling included), then over its second half
  // alone (what keeps moving once the residual motion has died out), and the end's energy.
  auto restRow = [&](const std::string& what, double dt, long steps, const BuiltScene& bs,
                     const State& half, const State& end, double wall) {
    const RestNumbers all = restNumbers(bs, start, end), late = restNumbers(bs, half, end);
    std::printf("  %-30s %10.3g %8ld %15.3e %15.3e %15.3e %16.3e %9.1f\n", what.c_str(), dt, steps,
                all.mean_creep, late.mean_creep, late.max_creep, all.ke_per_particle, wall);
  };
  for (double dt : dts) {
    const auto t0 = Clock::now();
    BulletDynamics bd(b.model, start);
    State half = start, end = start;
    long steps = 0;
    while (bd.time() < 0.5 * rest - 0.5 * dt) bd.step(dt), ++steps;
    bd.read(half);
    while (bd.time() < rest - 0.5 * dt) bd.step(dt), ++steps;
    bd.read(end);
    restRow("Bullet impulse solver", dt, steps, b, half, end, since(t0));
  }
  // facet with the scene's method and with each cheaper contact model, on the same pile.
  const std::vector<std::pair<std::string, std::vector<std::string>>> variants = {
      {"facet DEM (scene's method)", {}},
      {"facet, the study's point law",
       {"method.patch_law=\"point\"", "method.friction=\"pair_deepest\""}},
      {"facet, friction per point", {"method.friction=\"point\""}},
      {"facet, one point per pair", {"method.contact_points=\"deepest\""}}};
  for (const auto& [what, extra] : variants) {
    std::vector<std::string> all = sets;
    all.insert(all.end(), extra.begin(), extra.end());
    const Scene sv = loadScene(path, all);
    BuiltScene bv;
    buildScene(sv, bv);
    const auto t0 = Clock::now();
    Simulator sim(bv.model);
    sim.setProfiling(false);
    sim.restore(start);
    const double dt = bv.model.options.dt;
    long steps = 0;
    while (sim.state().time - start.time < 0.5 * rest - 0.5 * dt) sim.step(), ++steps;
    const State half = sim.state();
    while (sim.state().time - start.time < rest - 0.5 * dt) sim.step(), ++steps;
    restRow(what, dt, steps, bv, half, sim.state(), since(t0));
  }

  std::printf("\ndischarge from the same packing (orifice %.3g m, at most %.3g s):\n",
              sc.hopper.orifice, sc.discharge.max_time);
  std::printf("  %-30s %10s %8s %-10s %10s %12s %9s\n", "method", "dt (s)", "steps", "outcome",
              "fraction", "flow (kg/s)", "wall (s)");
  auto flowRow = [&](const std::string& what, double dt, long steps, const std::string& outcome,
                     double fraction, double flow, double wall) {
    std::printf("  %-30s %10.3g %8ld %-10s %10.3f %12.4g %9.1f\n", what.c_str(), dt, steps,
                outcome.c_str(), fraction, flow, wall);
  };
  for (double dt : dts) {
    const auto t0 = Clock::now();
    BulletDynamics bd(b.model, start);
    if (b.gate >= 0) bd.remove(b.gate);
    State st = start;
    std::vector<uint8_t> in(start.active);
    DischargeCounter count(sc, b, 0, 0);  // Bullet's clock starts at the opening
    long steps = 0;
    std::string outcome = "time limit";
    while (true) {
      bd.read(st);
      const DischargeCounter::Verdict v = count.update(
          bd.time(), st.x, [&](int i) { return in[i] != 0; },
          [&](int i) {
            bd.remove(i);
            in[i] = 0;
          });
      if (v == DischargeCounter::Verdict::Empty) outcome = "empty";
      if (v == DischargeCounter::Verdict::Blocked) outcome = "blocked";
      if (v == DischargeCounter::Verdict::Stopped) outcome = "stopped";
      if (v != DischargeCounter::Verdict::Flowing || bd.time() >= sc.discharge.max_time) break;
      bd.step(dt);
      ++steps;
    }
    count.sample(bd.time());
    const double fraction = count.dischargedMass() / b.total_mass;
    flowRow("Bullet impulse solver", dt, steps, outcome, fraction,
            steadyFlow(count.curve()).mass_rate, since(t0));
  }
  {
    RunOptions o;
    o.from = from;
    const RunResult r = runScene(sc, b, o);
    const std::string outcome = r.outcome == Outcome::Complete ? "empty" : outcomeName(r.outcome);
    flowRow("facet DEM", r.dt, r.steps, outcome, r.fraction, r.flow_rate_mass, r.wall_time);
  }
  return 0;
}

// Bullet's own rigid-body dynamics on a scene with fixed starting positions (the calibration
// scenes), at several time steps, against facet's run of the same scene; with --from, on a
// settled pile in a hopper and its discharge (benchBaselineHopper).
int benchBaseline(const BenchBaselineArgs& args) {
  const std::string& path = args.scene;
  const std::string& from = args.from;
  const std::vector<std::string>& sets = args.sets;
  std::vector<double> dts = args.dts;
  const double rest = args.rest;
  for (double dt : dts)
    if (!(dt > 0))
      throw std::runtime_error("--dt " + std::to_string(dt) +
                               ": expected a time step in s above 0");
  if (dts.empty()) dts = {1.0 / 60, 1.0 / 240, 1e-3, 1e-4};
  const Scene sc = loadScene(path, sets);
  if (!from.empty()) {
    if (!(rest > 0))
      throw std::runtime_error("--rest " + std::to_string(rest) +
                               ": expected a duration in s above 0");
    // Each row as it is measured: the whole comparison takes minutes.
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    BuiltScene b;
    buildScene(sc, b);
    if (b.gate < 0)
      throw std::runtime_error(path + ": --from needs a hopper scene with a gate (a [hopper])");
    return benchBaselineHopper(path, sets, sc, b, from, dts, rest);
  }
  if (sc.measure.type.empty())
    throw std::runtime_error(path + ": the baseline compares a [measure]; this scene has none");
  BuiltScene b;
  buildScene(sc, b);
  for (const Body& body : b.model.bodies)
    if (body.mobility == Mobility::Kinematic)
      throw std::runtime_error(path + ": moving walls are not part of the baseline");
  Simulator sim(b.model);
  for (int i : b.particles) {
    const ParticleSet& p = sc.particles[b.set_of[i]];
    if (p.positions.empty())
      throw std::runtime_error(path + ": the baseline needs particles with positions (no fill)");
    sim.activate(i, b.model.bodies[i].x0, b.model.bodies[i].q0, p.velocity, p.spin);
  }
  const State start = sim.state();
  std::printf("facet bench baseline: %s, %s (the input it should recover: %.4g)\n", sc.name.c_str(),
              sc.measure.type.c_str(), sc.measure.expected);
  std::printf("  %-34s %12s %10s %10s %10s\n", "method", "dt (s)", "steps", "value", "error");
  auto row = [&](const std::string& what, double dt, long steps, const MeasureResult& m) {
    if (m.done)
      std::printf("  %-34s %12.3g %10ld %10.4g %9.1f%%\n", what.c_str(), dt, steps, m.value,
                  100 * (m.value / m.expected - 1));
    else
      std::printf("  %-34s %12.3g %10ld %10s %10s\n", what.c_str(), dt, steps, "none", "-");
  };
  for (double dt : dts) {
    BulletDynamics bd(b.model, start);
    Measurement meas(sc.measure, sc, b);
    State st = start;
    long steps = 0;
    while (bd.time() < sc.run.duration) {
      bd.step(dt);
      ++steps;
      bd.read(st);
      meas.observe(b.model, st);
      if (meas.answered()) break;
    }
    row("Bullet impulse solver", dt, steps, meas.finish(b.model, st));
  }
  const RunResult r = runScene(sc, b, RunOptions{});
  row("facet DEM (" + std::string(sc.dt_auto ? "auto dt" : "scene dt") + ")", r.dt, r.steps,
      r.measured);
  return 0;
}

// Hull of tessellations from 8 to 100 000 points: time, corners kept and the volume's
// error against the tessellation's exact volume.
int benchHull() {
  std::printf("%-34s %8s %8s %8s %12s %10s\n", "tessellation", "points", "corners", "faces",
              "volume err", "time (ms)");
  for (const Tessellation& t :
       {gridCube(0.01, 40), icosphere(0.01, 3), icosphere(0.01, 5), icosphere(0.01, 6),
        uvSphere(0.01, 70, 110), uvSphere(0.01, 250, 400), cylinder(0.01, 0.02, 500),
        cylinder(0.01, 0.02, 5000)}) {
    const auto t0 = std::chrono::steady_clock::now();
    const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(t.points);
    const double ms =
        1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double v = tessellationMoments(t).volume;
    std::printf("%-34s %8zu %8zu %8zu %12.2e %10.1f\n", t.name.c_str(), t.points.size(),
                h.verts().size(), h.faces().size(), polyhedronMoments(h).volume / v - 1, ms);
    std::fflush(stdout);
  }
  return 0;
}

// The exact overlap of two sharp dice (issue 14's volume law), the first implementation's
// order of work against the prefiltered one, on the same pairs in one run: every pair of the
// five dice in random orientations, centres along a random direction at the distance where
// the overlap first exceeds 1 mm^3 (shallow: what a settled pile holds; by bisection), 0.3
// to 1 times the sum of their bounding radii (deep, and some apart), or 1 to 1.3 times the
// distance of first touch (apart, as most of a pile's candidate pairs are).
int benchOverlap() {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g;
  std::vector<ConvexPolyhedron> dice;
  for (const DieSpec& d : seedDice()) dice.push_back(sharpDie(d.kind, d.volume));
  struct PairPoses {
    PosedPolyhedron a, b;
  };
  const int n = 2000;
  std::vector<PairPoses> shallow(n), deep(n), apart(n);
  for (int k = 0; k < n; ++k) {
    const ConvexPolyhedron& ca = dice[k % 5];
    const ConvexPolyhedron& cb = dice[(k / 5) % 5];
    auto quat = [&] { return Quat(g(rng), g(rng), g(rng), g(rng)).normalized(); };
    const Quat qa = quat(), qb = quat();
    Vec3 dir(g(rng), g(rng), g(rng));
    dir.normalize();
    const double reach = ca.boundingRadius() + cb.boundingRadius();
    for (auto* set : {&deep, &shallow, &apart})
      posePolyhedron(ca, 0, qa, Vec3::Zero(), (*set)[k].a);
    posePolyhedron(cb, 0, qb, (0.3 + 0.7 * u(rng)) * reach * dir, deep[k].b);
    // The distances where the overlap first exceeds 1 mm^3 and where it first appears.
    auto bisect = [&](double above) {
      double lo = 0, hi = reach;  // overlapping at lo, not at hi
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        posePolyhedron(cb, 0, qb, mid * dir, shallow[k].b);
        (polyhedronOverlap(shallow[k].a, shallow[k].b).volume > above ? lo : hi) = mid;
      }
      return hi;
    };
    const double touch = bisect(0);
    posePolyhedron(cb, 0, qb, bisect(1e-9) * dir, shallow[k].b);
    posePolyhedron(cb, 0, qb, (1 + 0.3 * u(rng)) * touch * dir, apart[k].b);
  }
  std::printf(
      "facet bench overlap: %d pairs of sharp dice a set (every pair of d4, d6, d8, "
      "d10, d20), one thread\n",
      n);
  std::printf("%-44s %14s %14s %8s\n", "pairs", "first (us)", "prefilter (us)", "speedup");
  for (const auto& [name, set] : {std::pair<const char*, const std::vector<PairPoses>*>{
                                      "shallow (overlap up to 1 mm^3)", &shallow},
                                  {"deep (centres 0.3-1 x the reach apart)", &deep},
                                  {"apart (1-1.3 x the distance of first touch)", &apart}}) {
    double us[2] = {0, 0}, check[2] = {0, 0};
    const int reps = 20;
    for (int rep = 0; rep < reps; ++rep)
      for (int m = 0; m < 2; ++m) {  // interleaved: the machine's drift falls on both
        const auto t0 = std::chrono::steady_clock::now();
        for (const PairPoses& p : *set) check[m] += polyhedronOverlap(p.a, p.b, m == 1).volume;
        us[m] += 1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    for (double& t : us) t /= reps * static_cast<double>(set->size());
    if (check[0] != check[1]) throw std::runtime_error("bench overlap: the two orders differ");
    std::printf("%-44s %14.3f %14.3f %8.2f speedup\n", name, us[0], us[1], us[0] / us[1]);
  }
  return 0;
}

// The 2D disc path (seeds.md study 3): the 3100-disc hopper filled, settled and discharged
// for `discharge` seconds, each stage's time per step and per disc-step (the discs in the
// silo: all of them while filling ends and settling, their mean over the discharge curve).
int benchDiscs(const BenchDiscsArgs& args) {
  if (!std::ifstream(args.scene))
    throw std::runtime_error(args.scene +
                             ": no such scene file (run from the repository's top folder, or "
                             "give --scene)");
  if (!(args.discharge > 0))
    throw std::runtime_error("--discharge: expected a duration in s above 0");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::vector<std::string> sets = args.sets;
  char max_time[64];
  std::snprintf(max_time, sizeof max_time, "discharge.max_time=%.17g", args.discharge);
  sets.push_back(max_time);
  sets.push_back("output.snapshot_interval=0");
  const Scene sc = loadScene(args.scene, sets);
  if (!sc.two_d) throw std::runtime_error(args.scene + ": expected a 2D scene (dimension = 2)");
  BuiltScene b;
  buildScene(sc, b);
  const long n = static_cast<long>(b.particles.size());
  std::printf("facet bench discs: %s, %ld discs, dt = %.3g s, %d thread(s)\n", args.scene.c_str(),
              n, b.model.options.dt, resolveThreads(b.model.options.threads));
  RunOptions o;
  o.profile = true;
  const RunResult r = runScene(sc, b, o);
  if (!r.ran())
    throw std::runtime_error(args.scene + ": " + outcomeName(r.outcome) + ": " + r.message);
  // The discharge's mean count of discs still in: over the curve's points, evenly spaced.
  double in = 0;
  for (const CurvePoint& p : r.curve) in += static_cast<double>(n - p.particles);
  const double in_discharge = r.curve.empty() ? static_cast<double>(n) : in / r.curve.size();
  std::printf("  %-10s %9s %10s %10s %12s %16s\n", "stage", "steps", "sim (s)", "wall (s)",
              "ms/step", "us/disc-step");
  Profile discharge;
  for (const StageStat& st : r.stages) {
    if (st.steps == 0) continue;
    const double discs = st.stage == StageKind::Discharge ? in_discharge : static_cast<double>(n);
    std::printf("  %-10s %9ld %10.4f %10.2f %12.4f %16.3f\n", stageName(st.stage), st.steps,
                st.sim_time, st.wall_time, 1e3 * st.wall_time / st.steps,
                1e6 * st.wall_time / st.steps / discs);
    if (st.stage == StageKind::Discharge) discharge = st.profile;
  }
  std::printf("  (discharge: %.0f discs in on average; %s, %.4g kg/s)\n", in_discharge,
              r.message.c_str(), r.flow_rate_mass);
  std::printf("  the discharge step by stage:\n");
  profileTable(discharge);
  std::printf("  peak memory (resident): %.1f MB\n", peakMemoryKb() / 1024.0);
  return 0;
}

// Spheres in a mesh hopper (study 4's cone: 512 long thin triangles, whose AABBs reach far
// into the hopper): the scene's particles dropped from a lattice and poured for `pour`
// seconds, then from that one state `steps` steps with Bullet's broadphase every step and
// with the Verlet list, each timed; the two states after must be the same bits.
int benchMesh(const BenchMeshArgs& args) {
  if (!std::ifstream(args.scene))
    throw std::runtime_error(args.scene +
                             ": no such scene file (run from the repository's top folder, or "
                             "give --scene)");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  auto build = [&](double skin, BuiltScene& b) {
    std::vector<std::string> sets = args.sets;
    char s[64];
    std::snprintf(s, sizeof s, "method.broadphase_skin=%.17g", skin);
    sets.push_back(s);
    buildScene(loadScene(args.scene, sets), b);
  };
  BuiltScene with, without;
  build(args.skin, with);
  build(0, without);
  // The lattice: spacing 1.05 largest diameters, inside the fill region.
  const Scene sc = loadScene(args.scene, args.sets);
  double dmax = 0;
  for (int i : with.particles)
    dmax = std::max(dmax, 2 * with.model.shapes[with.model.bodies[i].shape].bounding_radius);
  const double h = 1.05 * dmax;
  const Vec3 lo = sc.fill.lo, hi = sc.fill.hi;
  const int nx = std::max(1, static_cast<int>((hi.x() - lo.x()) / h) + 1);
  const int ny = std::max(1, static_cast<int>((hi.y() - lo.y()) / h) + 1);
  Simulator prep(with.model);
  int k = 0;
  for (int i : with.particles) {
    const Vec3 x(lo.x() + h * (k % nx), lo.y() + h * ((k / nx) % ny), lo.z() + h * (k / (nx * ny)));
    prep.activate(i, x, Quat::Identity());
    ++k;
  }
  std::string sets;
  for (const std::string& s : args.sets) sets += " --set " + s;
  std::printf(
      "facet bench mesh: %s%s, %zu spheres from a %d x %d lattice (%.3g m apart), %zu "
      "bodies, dt = %.3g s, %d thread(s)\n",
      args.scene.c_str(), sets.c_str(), with.particles.size(), nx, ny, h, with.model.bodies.size(),
      with.model.options.dt, resolveThreads(with.model.options.threads));
  while (prep.state().time < args.pour) prep.step();
  std::printf("  poured %.3g s (%ld steps); then %d steps each from that state:\n", args.pour,
              prep.state().step, args.steps);
  struct Timed {
    double ms_per_step;
    long runs, candidates, contacts;
    uint64_t hash;
  };
  auto time = [&](const BuiltScene& b) {
    Simulator sim(b.model);
    sim.restore(prep.state());
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < args.steps; ++s) sim.step();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const CollideCounts& c = sim.counts();
    return Timed{1e3 * wall / args.steps, sim.broadphaseRuns(), c.candidate_pairs / c.steps,
                 c.contact_pairs / c.steps, stateHash(sim.state())};
  };
  const Timed a = time(without), b = time(with);
  std::printf("  %-34s %10s %16s %16s %14s\n", "method", "ms/step", "broadphase runs",
              "candidates/step", "contacts/step");
  std::printf("  %-34s %10.4f %16ld %16ld %14ld\n", "broadphase every step", a.ms_per_step, a.runs,
              a.candidates, a.contacts);
  char label[64];
  std::snprintf(label, sizeof label, "Verlet list, skin %.3g m", args.skin);
  std::printf("  %-34s %10.4f %16ld %16ld %14ld\n", label, b.ms_per_step, b.runs, b.candidates,
              b.contacts);
  std::printf("  speedup %.2f; final states %s (hash %016llx)\n", a.ms_per_step / b.ms_per_step,
              a.hash == b.hash ? "the same bits" : "DIFFER",
              static_cast<unsigned long long>(b.hash));
  std::printf("  peak memory (resident): %.1f MB\n", peakMemoryKb() / 1024.0);
  return a.hash == b.hash ? 0 : 1;
}

int benchSteps(const std::string& which) {
  const int measure = 2000;
  Model model;
  int first = 0;
  double hx, hy, spacing;
  if (which == "heap") {
    first = buildDiceHeap(model, 1);
    hx = hy = 0.10;
    spacing = 0.027;
  } else if (which == "spheres") {
    first = buildSphereSlice(model, 1);
    hx = 0.225;
    hy = 0.0125;
    spacing = 0.0205;
  } else {
    throw std::invalid_argument("benchSteps: '" + which + "' (expected heap or spheres)");
  }
  model.options.thread_tuning = false;  // the step on the thread count asked for
  model.finalize();
  for (const auto& w : model.stability().warnings) std::cerr << "warning: " << w << "\n";
  Simulator sim(model);
  placeOnGrid(sim, first, hx, hy, spacing, 0.002, 7);
  std::printf("facet bench %s: %zu bodies, critical dt %.3g s, %.1f steps per contact\n",
              which.c_str(), model.bodies.size(), model.stability().dt_critical,
              model.stability().steps_per_contact);
  std::printf("settling the %s...\n", which.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  sim.setProfiling(false);
  std::vector<int> particles;
  for (int i = first; i < static_cast<int>(model.bodies.size()); ++i) particles.push_back(i);
  SettleCriteria c;
  c.ke_per_particle = 1e-7;
  c.min_time = 0.05;  // (s) the grid starts at rest: let it fall first, as the stage does
  c.max_time = 1.5;
  settle(sim, particles, c, [&](double ke) {
    if (sim.state().step % 1000 == 0)
      std::fprintf(stderr, "\r  t = %.3f s, kinetic energy %.3e J per particle   ",
                   sim.state().time, ke);
  });
  const double ts = sim.state().time;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "\n");
  std::printf("settled for %.3f s of simulated time in %.1f s wall time\n", ts, wall);
  sim.setProfiling(true);
  sim.resetProfile();
  for (int k = 0; k < measure; ++k) sim.step();
  report(which.c_str(), sim, static_cast<int>(sim.contactPoints().size()));
  return 0;
}
}  // namespace facet::cli
