#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "cli/commands.h"
#include "core/scenarios.h"
#include "core/world.h"

namespace facet::cli {
namespace {

void report(const char* what, const Simulator& sim, int contacts) {
  const StageTimes& t = sim.times();
  const double n = static_cast<double>(t.steps);
  auto ms = [&](double s) { return 1e3 * s / n; };
  std::printf("%s: %ld steps, %d contact points in the last step, dt = %g s\n", what, t.steps, contacts,
              sim.model().options.dt);
  std::printf("  broadphase   %8.4f ms/step\n", ms(t.broadphase));
  std::printf("  narrowphase  %8.4f ms/step\n", ms(t.narrowphase));
  std::printf("  manifold     %8.4f ms/step\n", ms(t.manifold));
  std::printf("  forces       %8.4f ms/step\n", ms(t.forces));
  std::printf("  integration  %8.4f ms/step\n", ms(t.integration));
  std::printf("  whole step   %8.4f ms/step\n", ms(t.total()));
  std::printf("  ratio of whole step to collision detection: %.3f\n", t.total() / t.detection());
}

}  // namespace

int bench(int argc, char** argv) {
  if (argc < 1) {
    std::cerr << "facet bench: expected 'heap' or 'spheres'\n";
    return 2;
  }
  const std::string which = argv[0];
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
  std::printf("facet bench %s: %zu bodies, critical dt %.3g s, %.1f steps per contact\n", which.c_str(),
              model.bodies.size(), model.stability().dt_critical, model.stability().steps_per_contact);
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

int demo(int, char**) {
  std::cerr << "facet demo: not built yet\n";
  return 1;
}

}  // namespace facet::cli
