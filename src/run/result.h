// What a run reports: how it ended, what each stage cost, the discharge curve and the
// numbers derived from it. Units: SI.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "core/profile.h"
#include "run/measure.h"
#include "run/packing.h"
#include "scene/scene.h"

namespace facet {

// How a run ended. Complete, Blocked, Stopped and TimeLimit are runs that ran (exit 0).
enum class Outcome {
  Complete,     // every stage done (the silo emptied, or the run stage's time)
  Blocked,      // no particle left for blocked_after with some resting over the orifice
  Stopped,      // the flow ended with the rest in dead zones beside the orifice
  TimeLimit,    // [discharge] max_time reached while flowing
  Interrupted,  // Ctrl-C (or a probe's stop flag)
  BlowUp,       // a guard stopped the run
  Error,        // an invalid input found while running
};
const char* outcomeName(Outcome o);  // "complete", "blocked", "stopped", "time limit", ...

// One point of the discharge curve. Two clocks: "discharged" counts a particle when it is
// removed, exit_depth below the orifice (facet's bookkeeping); "passed" counts it at the
// time its centre last crossed the orifice plane going down (the experiment's clock: a die
// is discharged when it leaves the hopper). A particle that crosses and comes back up
// counts once, at its last crossing, when it is finally removed.
struct CurvePoint {
  double t = 0;                                 // time since the gate opened (s)
  int particles = 0;                            // discharged (removed) so far
  double mass = 0;                              // (kg)
  double fraction = 0;                          // of the particles' total mass
  int passed = 0;                               // past the orifice plane by t (and removed since)
  double passed_mass = 0, passed_fraction = 0;  // (kg), (-)
  // At rest in the hopper at t, all of it and the layer on the bottom walls (kg; packing.h,
  // RestingMass; NaN where not measured).
  double resting_mass = std::nan(""), wall_layer_resting_mass = std::nan("");
};

struct StageStat {
  StageKind stage = StageKind::Run;
  long steps = 0;
  double sim_time = 0, wall_time = 0;  // (s)
  Profile profile;                     // the step's stages (with RunOptions::profile)
  double dt = 0;                       // its time step (s)
};

struct RunResult {
  Outcome outcome = Outcome::Complete;
  std::string message;                 // why it stopped, where
  std::string output_error;            // a failure to write the outputs ("" = none)
  std::string stage = "start";         // the stage it stopped in ("start": before the first)
  double sim_time = 0, wall_time = 0;  // (s)
  double render_wall = 0;              // of the wall time, spent in observers (rendering) (s)
  long steps = 0;
  int pieces = 1;  // processes the run took: 1 + the times it was resumed from a checkpoint
  double dt = 0;   // (s)
  double fill_end = -1, settle_end = -1, open_time = -1;  // simulated times (s)
  double settle_ke = -1;  // kinetic energy per particle at the end of settling (J)
  bool settled = false;
  double packing_height = -1;  // free-surface height above the orifice before opening (m)
  PackingStats packing;        // the packing before opening (after settle)
  FlowPattern flow_pattern;    // near the walls and the centre line, at half the mass out
  int particles = 0, discharged = 0;
  double total_mass = 0;                     // of the particles (kg)
  double discharged_mass = 0, fraction = 0;  // (kg), (-)
  bool blocked = false;
  double blocked_at = -1;     // time since opening of the last particle out (s)
  double flow_rate_mass = 0;  // over the steady part (kg/s)
  // On the orifice clock (CurvePoint's "passed"): the 20-80 % slope of that curve (kg/s),
  // the time from opening to the first particle through the orifice and to the steady rate
  // (timeToSteady) (s; -1: not reached).
  double flow_rate_passed = 0, first_through = -1, steady_after = -1;
  double flow_rate_count = 0;  // (particles/s)
  std::vector<CurvePoint> curve;
  // Per body: time from the opening to its crossing of the orifice plane (s), -1 if it did
  // not leave in this run's discharge stage (still in, or out before a restart's snapshot).
  std::vector<double> crossed_at;
  std::vector<Vec3> crossed_v;  // per body: its velocity as it crossed (m/s)
  std::vector<Vec3> x_at_open;  // per body: its position as the gate opened (m), if it did
  std::vector<uint8_t> active_at_open;
  std::vector<StageStat> stages;  // what each stage cost
  MeasureResult measured;         // the calibration measurement, if the scene has one
  bool ran() const;               // Complete, Blocked, Stopped or TimeLimit
};

// The steady flow rate: a least-squares line through the curve between 20 % and 80 % of what
// left (kg/s and particles/s); what left over the whole time if fewer than 3 points lie there.
struct SteadyFlow {
  double mass_rate = 0;   // (kg/s)
  double count_rate = 0;  // (particles/s)
};
SteadyFlow steadyFlow(const std::vector<CurvePoint>& curve);
// The same on the orifice clock (the "passed" columns).
SteadyFlow steadyFlowPassed(const std::vector<CurvePoint>& curve);
// The first time since opening at which the mass passed in the last `window` s, over that
// window, comes within `tol` of `rate` (kg/s): the end of the first steady window (s), -1
// if it never does.
constexpr double kSteadyWindow = 0.1, kSteadyTolerance = 0.1;  // (s), (-)
double timeToSteady(const std::vector<CurvePoint>& curve, double rate,
                    double window = kSteadyWindow, double tol = kSteadyTolerance);

}  // namespace facet
