#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <stdexcept>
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

namespace {

// Writes `text` to `path` through a temporary file and a rename: complete or absent.
void writeAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write '" + tmp + "'");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error("writing '" + path + "' failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename to '" + path + "'");
}

}  // namespace

int demo(int argc, char** argv) {
  std::string out = "out/demo";
  int count = 120;
  double duration = 0.6;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) {
      if (i + 1 >= argc) throw std::runtime_error(std::string("option ") + a + " needs " + what);
      return std::string(argv[++i]);
    };
    if (a == "--out")
      out = value("a directory");
    else if (a == "--dice")
      count = std::stoi(value("a number of dice"));
    else if (a == "--time")
      duration = std::stod(value("a simulated time in s"));
    else
      throw std::runtime_error("unknown option '" + a +
                               "' (expected --out DIR, --dice N, --time S)");
  }
  if (count < 1 || count > 322)
    throw std::runtime_error("--dice " + std::to_string(count) + ": expected 1 to 322");
  if (!(duration > 0)) throw std::runtime_error("--time: expected a positive time in s");
  if (std::system(("mkdir -p '" + out + "'").c_str()) != 0)
    throw std::runtime_error("cannot create '" + out + "'");
  Model model;
  const int first = buildDiceHeap(model, 3);
  model.bodies.resize(first + count);
  model.finalize();
  for (const auto& w : model.stability().warnings) std::cerr << "warning: " << w << "\n";
  Simulator sim(model);
  placeOnGrid(sim, first, 0.10, 0.10, 0.027, 0.002, 5);
  std::printf("facet demo: %d rounded dice (the study's mix) dropped into a 20 x 20 cm box\n",
              count);
  std::printf("  dt = %g s, critical dt %.3g s, %.0f steps per contact; %g s of simulated time\n",
              model.options.dt, model.stability().dt_critical, model.stability().steps_per_contact,
              duration);
  std::string csv = "time_s,body,shape,x_m,y_m,z_m,qw,qx,qy,qz,speed_m_per_s\n";
  const auto t0 = std::chrono::steady_clock::now();
  const int every =
      static_cast<int>(std::lround(0.01 / model.options.dt));  // 100 frames per second
  const long steps = std::lround(duration / model.options.dt);
  char line[256];
  for (long k = 0; k <= steps; ++k) {
    if (k % every == 0) {
      const State& st = sim.state();
      for (size_t i = first; i < model.bodies.size(); ++i) {
        std::snprintf(line, sizeof line, "%.4f,%zu,%s,%.6e,%.6e,%.6e,%.9f,%.9f,%.9f,%.9f,%.4e\n",
                      st.time, i, model.shapes[model.bodies[i].shape].name.c_str(), st.x[i].x(),
                      st.x[i].y(), st.x[i].z(), st.q[i].w(), st.q[i].x(), st.q[i].y(), st.q[i].z(),
                      st.v[i].norm());
        csv += line;
      }
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double done = static_cast<double>(k) / steps;
      std::fprintf(stderr, "\r  t = %.3f s of %.3f s, %.0f steps/s, about %.0f s left   ",
                   sim.state().time, duration, k / std::max(wall, 1e-9),
                   done > 0 ? wall * (1 - done) / done : 0.0);
    }
    if (k < steps) sim.step();
  }
  std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeAtomically(out + "/trajectory.csv", csv);
  std::snprintf(
      line, sizeof line,
      "{\n  \"dice\": %d,\n  \"simulated_time_s\": %.6g,\n  \"steps\": %ld,\n  \"dt_s\": %g,\n"
      "  \"wall_time_s\": %.3f,\n  \"kinetic_energy_J\": %.6e,\n  \"contact_points\": %zu\n}\n",
      count, sim.state().time, steps, model.options.dt, wall, sim.kineticEnergy(),
      sim.contactPoints().size());
  writeAtomically(out + "/summary.json", line);
  std::printf("wrote %s/trajectory.csv (poses at 100 frames/s) and %s/summary.json in %.1f s\n",
              out.c_str(), out.c_str(), wall);
  return 0;
}

}  // namespace facet::cli
