// Counting a discharge: the one counter that the run's discharge stage, the benchmarks and
// Bullet's dynamics baseline all use. A particle is out when its centre is exit_depth below
// the orifice (z < exit_z) and is removed then; it counts as past the orifice at the time
// its centre last crossed the orifice plane (z = 0) going down, found by linear
// interpolation between updates (result.h, CurvePoint). The blockage clock waits while a
// particle is below the orifice plane (on its way out); with none out for blocked_after,
// the flow is blocked if particles rest over the orifice, else stopped (dead zones).
#pragma once
#include <functional>
#include <vector>

#include "run/packing.h"
#include "run/result.h"

namespace facet {

struct BuiltScene;
struct Scene;

class DischargeCounter {
 public:
  enum class Verdict { Flowing, Empty, Blocked, Stopped };
  // Counting starts at time `now` (s), the gate having opened at `open_time` (s), with
  // `discharged` particles of `mass` (kg) already out.
  DischargeCounter(const Scene& scene, const BuiltScene& built, double open_time, double now,
                   int discharged = 0, double mass = 0);
  // One pass at time t over positions x (m): each active particle below exit_z is counted
  // and `remove`d; a curve point is taken every curve_interval.
  // With `v` (m/s), each particle's velocity at the first update below the orifice plane
  // is kept (crossingVelocities), and the curve points carry the resting mass (RestingMass).
  Verdict update(double t, const std::vector<Vec3>& x, const std::function<bool(int)>& active,
                 const std::function<void(int)>& remove, const std::vector<Vec3>* v = nullptr);
  void sample(double t);  // a curve point at t (the last one, when the stage ends)
  // The last curve point, at the stage's end, with the resting mass measured there when `v`
  // is given (update() measures it only at the points it takes).
  void finish(double t, const std::vector<Vec3>& x, const std::function<bool(int)>& active,
              const std::vector<Vec3>* v = nullptr);

  // The curve with both clocks filled in (the "passed" columns need the removals after
  // each point's time, so they are filled from the crossing times at the end).
  std::vector<CurvePoint> curve() const;
  // Time from the opening to the first crossing of a particle since removed (s), -1: none.
  double firstThrough() const;
  // Per body: the time from the opening to its crossing of the orifice plane, for the
  // particles this counter removed (s); -1 for the rest.
  std::vector<double> crossingTimes() const;
  // Per body: its velocity as it crossed (m/s), NaN where not kept.
  const std::vector<Vec3>& crossingVelocities() const { return k_.crossed_v; }
  int discharged() const { return k_.discharged; }
  double dischargedMass() const { return k_.mass; }  // (kg)
  int remaining() const { return k_.remaining; }     // active particles at the last update
  int overOrifice() const { return k_.over; }        // resting over it, when blocked or stopped
  double lastOut() const { return k_.last_out; }     // time the last particle left (s)

  // Everything the counter has counted so far: a checkpoint saves it, and a counter made
  // for the same scene and opening continues from it bit for bit (restore).
  struct Passage {
    double t, mass;  // crossing time (s), mass (kg)
    int body;
  };
  struct Books {
    double last_out = 0, next_sample = 0;  // the last particle out, the next curve point (s)
    int discharged = 0, remaining = 0, over = 0;
    double mass = 0;      // discharged (kg)
    RestingMass resting;  // at the last curve point with velocities (NaN before)
    std::vector<CurvePoint> curve;
    std::vector<Passage> passed;    // the removed particles' last downward crossings
    std::vector<double> last_z;     // per body: z at the last update (m), NaN before
    std::vector<double> crossed;    // per body: time of the last downward crossing, -1 if above
    std::vector<Vec3> crossed_v;    // per body: velocity just after it (m/s), NaN if not kept
    std::vector<double> fall_z;     // per body below the plane: z where it last held the clock (m)
    double last_t = 0;              // time of the last update (s)
    int passed_before = 0;          // removed before this counter started (a restart)
    double passed_mass_before = 0;  // (kg)
  };
  const Books& books() const { return k_; }
  // Throws std::runtime_error if the books are of another body count.
  void restore(const Books& books);

 private:
  const Scene& scene_;
  const BuiltScene& built_;
  double open_time_;
  double d_mean_;  // the particles' mean equivalent diameter (m)
  Books k_;
};

}  // namespace facet
