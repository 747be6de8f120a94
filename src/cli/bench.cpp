#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "collision/bullet_dynamics.h"
#include "core/scenarios.h"
#include "core/world.h"
#include "scene/runner.h"

namespace facet::cli {
namespace {

void report(const char* what, const Simulator& sim, int contacts) {
  const StageTimes& t = sim.times();
  const double n = static_cast<double>(t.steps);
  auto ms = [&](double s) { return 1e3 * s / n; };
  std::printf("%s: %ld steps, %d contact points in the last step, dt = %g s\n", what, t.steps,
              contacts, sim.model().options.dt);
  std::printf("  broadphase   %8.4f ms/step\n", ms(t.broadphase));
  std::printf("  narrowphase  %8.4f ms/step\n", ms(t.narrowphase));
  std::printf("  manifold     %8.4f ms/step\n", ms(t.manifold));
  std::printf("  forces       %8.4f ms/step\n", ms(t.forces));
  std::printf("  integration  %8.4f ms/step\n", ms(t.integration));
  std::printf("  whole step   %8.4f ms/step\n", ms(t.total()));
  std::printf("  ratio of whole step to collision detection: %.3f\n", t.total() / t.detection());
}

}  // namespace

// The full 60-degree slice-hopper scene of 322 dice (fill, settle, discharge), and the same
// rig with the study's 322 spheres as the baseline measured in the same run.
int benchHopper(int argc, char** argv) {
  std::string dice = "scenes/slice_hopper_60_dice.toml",
              spheres = "scenes/slice_hopper_60_spheres.toml";
  std::vector<std::string> sets, baseSets;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scene" && i + 1 < argc)
      dice = argv[++i];
    else if (a == "--baseline" && i + 1 < argc)
      spheres = argv[++i];
    else if (a == "--set" && i + 1 < argc)
      sets.push_back(argv[++i]);
    else if (a == "--baseline-set" && i + 1 < argc)
      baseSets.push_back(argv[++i]);
    else
      throw std::runtime_error(
          "unknown option '" + a +
          "' (expected --scene FILE, --baseline FILE, --set KEY=VALUE, --baseline-set KEY=VALUE)");
  }
  for (const std::string& f : {dice, spheres})
    if (!std::ifstream(f))
      throw std::runtime_error(f +
                               ": no such scene file (run from the repository's top folder, or "
                               "give --scene and --baseline)");
  struct Figures {
    RunResult r;
    double dt, spc;
    std::size_t particles;
  };
  auto measure = [&](const std::string& file, const std::vector<std::string>& with) {
    const Scene sc = loadScene(file, with);
    BuiltScene b;
    buildScene(sc, b);
    std::fprintf(stderr, "running %s (%zu particles)...\n", file.c_str(), b.particles.size());
    RunOptions o;
    o.log = nullptr;
    Figures f{runScene(sc, b, o), b.model.options.dt, b.model.stability().steps_per_contact,
              b.particles.size()};
    if (f.r.status != "complete" && f.r.status != "blocked" && f.r.status != "stopped")
      throw std::runtime_error(file + ": " + f.r.status + ": " + f.r.message);
    return f;
  };
  const Figures d = measure(dice, sets), s = measure(spheres, baseSets);
  auto print = [](const char* what, const Figures& f) {
    std::printf("%zu %s: dt = %.3g s, %.0f steps per contact, %s\n", f.particles, what, f.dt, f.spc,
                f.r.message.c_str());
    std::printf("  %-10s %9s %10s %10s %12s\n", "stage", "steps", "sim (s)", "wall (s)", "steps/s");
    long steps = 0;
    double wall = 0, sim = 0;
    for (const StageStat& st : f.r.stages) {
      std::printf("  %-10s %9ld %10.4f %10.2f %12.0f\n", st.name.c_str(), st.steps, st.sim_time,
                  st.wall_time, st.steps > 0 ? st.steps / st.wall_time : 0.0);
      steps += st.steps, wall += st.wall_time, sim += st.sim_time;
    }
    std::printf("  %-10s %9ld %10.4f %10.2f %12.0f\n", "whole", steps, sim, wall, steps / wall);
  };
  print("rounded dice (the study's mix)", d);
  print("spheres (the baseline)", s);
  auto rate = [](const Figures& f, const char* stage) {
    for (const StageStat& st : f.r.stages)
      if (st.name == stage) return st.steps / st.wall_time;
    return 0.0;
  };
  std::printf("ratio of sphere to dice steps/s: whole run %.2f, discharge %.2f\n",
              (s.r.steps / s.r.wall_time) / (d.r.steps / d.r.wall_time),
              rate(s, "discharge") / rate(d, "discharge"));
  return 0;
}

// Bullet's own rigid-body dynamics on a scene with fixed starting positions (the calibration
// scenes), at several time steps, against facet's run of the same scene.
int benchBaseline(int argc, char** argv) {
  std::string path;
  std::vector<std::string> sets;
  std::vector<double> dts;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc)
      sets.push_back(argv[++i]);
    else if (a == "--dt" && i + 1 < argc)
      dts.push_back(parseNumber(a, argv[++i], "a time step in s"));
    else if (!a.empty() && a[0] != '-' && path.empty())
      path = a;
    else
      throw std::runtime_error("unknown option '" + a +
                               "' (expected SCENE [--dt S ...] [--set K=V])");
  }
  if (path.empty()) throw std::runtime_error("usage: facet bench baseline SCENE.toml [--dt S ...]");
  if (dts.empty()) dts = {1.0 / 60, 1.0 / 240, 1e-3, 1e-4};
  const Scene sc = loadScene(path, sets);
  if (sc.measure.type.empty())
    throw std::runtime_error(path + ": the baseline compares a [measure]; this scene has none");
  BuiltScene b;
  buildScene(sc, b);
  for (const Body& body : b.model.bodies)
    if (body.kind == BodyKind::Kinematic)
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
      if (meas.observe(b.model, st)) break;
    }
    row("Bullet impulse solver", dt, steps, meas.finish(b.model, st));
  }
  const RunResult r = runScene(sc, b, RunOptions{});
  row("facet DEM (" + std::string(sc.dt_auto ? "auto dt" : "scene dt") + ")", r.dt, r.steps,
      r.measured);
  return 0;
}

int bench(int argc, char** argv) {
  if (argc < 1) {
    std::cerr << "facet bench: expected 'heap', 'spheres', 'hopper', 'baseline' or 'render'\n";
    return 2;
  }
  const std::string which = argv[0];
  if (which == "hopper") return benchHopper(argc - 1, argv + 1);
  if (which == "baseline") return benchBaseline(argc - 1, argv + 1);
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
    std::cerr << "facet bench: unknown benchmark '" << which << "' (expected heap or spheres)\n";
    return 2;
  }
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
  sim.setTiming(false);
  const double ts = settle(sim, 1e-7, 1.5, [](double t, double ke) {
    std::fprintf(stderr, "\r  t = %.3f s, kinetic energy %.3e J   ", t, ke);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "\n");
  std::printf("settled for %.3f s of simulated time in %.1f s wall time\n", ts, wall);
  sim.setTiming(true);
  sim.resetTimes();
  for (int k = 0; k < measure; ++k) sim.step();
  report(which.c_str(), sim, static_cast<int>(sim.contactPoints().size()));
  return 0;
}
}  // namespace facet::cli
