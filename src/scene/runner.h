// The stages of a scene (fill, settle, open, discharge, run), its measurements and its
// output files. The command line is a thin layer over runScene.
#pragma once
#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace facet {

class Simulator;

struct RunOptions {
  std::string out_dir;          // empty: write nothing
  std::string from;             // a snapshot to start from (its completed stages are skipped)
  std::ostream* log = nullptr;  // progress lines (also kept for out_dir/log.txt)
  double progress_every = 2.0;  // wall-clock seconds between progress lines
  const std::atomic<bool>* stop = nullptr;  // set by Ctrl-C: stop cleanly, write what exists
  // Called every frame_interval of simulated time (s), from the first step on (a renderer).
  std::function<void(const Simulator&)> on_frame;
  double frame_interval = 0;
};

struct CurvePoint {
  double t = 0;         // time since the gate opened (s)
  int particles = 0;    // discharged so far
  double mass = 0;      // (kg)
  double fraction = 0;  // of the particles' total mass
};

struct StageStat {
  std::string name;
  long steps = 0;
  double sim_time = 0, wall_time = 0;  // (s)
  double render_wall = 0;              // of the wall time, spent rendering frames (s)
};

struct RunResult {
  std::string status =
      "complete";       // complete | blocked | time limit | interrupted | blow-up | error
  std::string message;  // why it stopped, where
  std::string stage;    // the stage it stopped in
  double sim_time = 0, wall_time = 0;  // (s)
  double render_wall = 0;              // of the wall time, spent rendering frames (s)
  long steps = 0;
  double dt = 0;                                          // (s)
  double fill_end = -1, settle_end = -1, open_time = -1;  // simulated times (s)
  double settle_ke = -1;  // kinetic energy per particle at the end of settling (J)
  bool settled = false;
  double packing_height = -1;  // free-surface height above the orifice before opening (m)
  int particles = 0, discharged = 0;
  double discharged_mass = 0, fraction = 0;  // (kg), (-)
  bool blocked = false;
  double blocked_at = -1;      // time since opening of the last particle out (s)
  double flow_rate_mass = 0;   // over the steady part (kg/s)
  double flow_rate_count = 0;  // (particles/s)
  std::vector<CurvePoint> curve;
  std::vector<StageStat> stages;  // what each stage cost
  MeasureResult measured;         // the calibration measurement, if the scene has one
};

// The steady flow rate: a least-squares line through the curve between 20 % and 80 % of what
// left (kg/s and particles/s); what left over the whole time if fewer than 3 points lie there.
struct SteadyFlow {
  double mass_rate = 0;   // (kg/s)
  double count_rate = 0;  // (particles/s)
};
SteadyFlow steadyFlow(const std::vector<CurvePoint>& curve);

// The one-screen summary of what a scene will do (particles, masses, time steps).
std::string describeScene(const Scene& scene, const BuiltScene& built);

// Refuses particles that cannot fit: between the plates of a slice hopper in any orientation,
// in the fill region, or (by volume) in the silo. Throws SceneError.
void checkFit(const Scene& scene, const BuiltScene& built);

// Runs the stages. Returns normally for every outcome (status says which); output files are
// written through temporary names, so each is complete or absent.
RunResult runScene(const Scene& scene, BuiltScene& built, const RunOptions& options);

// The summary as JSON (units in the key names).
std::string summaryJson(const Scene& scene, const RunResult& r);

}  // namespace facet
