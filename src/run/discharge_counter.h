// Counting a discharge: the one counter that the run's discharge stage, the benchmarks and
// Bullet's dynamics baseline all use. A particle is out when its centre is exit_depth below
// the orifice (z < exit_z); the blockage clock waits while a particle is below the orifice
// plane (on its way out); with none out for blocked_after, the flow is blocked if particles
// rest over the orifice, else stopped (dead zones beside it).
#pragma once
#include <functional>
#include <vector>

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
  Verdict update(double t, const std::vector<Vec3>& x, const std::function<bool(int)>& active,
                 const std::function<void(int)>& remove);
  void sample(double t);  // a curve point at t (the last one, when the stage ends)

  const std::vector<CurvePoint>& curve() const { return curve_; }
  int discharged() const { return discharged_; }
  double dischargedMass() const { return mass_; }  // (kg)
  int remaining() const { return remaining_; }     // active particles at the last update
  int overOrifice() const { return over_; }        // resting over it, when blocked or stopped
  double lastOut() const { return last_out_; }     // time the last particle left (s)

 private:
  const Scene& scene_;
  const BuiltScene& built_;
  double open_time_, last_out_, next_sample_;
  int discharged_, remaining_ = 0, over_ = 0;
  double mass_;
  std::vector<CurvePoint> curve_;
};

}  // namespace facet
