// Calibration measurements: the tests the dice study made to obtain its inputs (seeds.md,
// study 1), made on a simulated scene, so that each reports the value it measures beside the
// input it should recover.
//   rebound  drop from h0, e = sqrt(h1 / h0) from the first rebound's apex
//   slide    a plane tilted slowly until the particle slides, mu = tan(theta)
//   rollout  a sphere rolls off a ramp from drop height h and runs D on the flat, mu_r = h / D
//   repose   the heaps left on a flat-bottomed rig after discharge, their slope angle
#pragma once
#include <string>

#include "run/observer.h"
#include "scene/scene.h"

namespace facet {

struct MeasureResult {
  bool done = false;
  std::string quantity;  // "e", "mu", "mu_r", "angle of repose (deg)"
  double value = -1;
  double expected = -1;
  double corrected = -1;  // rollout: h / (D + h / tan theta), the ramp's loss counted
  std::string detail;     // how it was measured, with the raw numbers
};

// An observer of every step until it has its answer.
class Measurement : public RunObserver {
 public:
  Measurement(const MeasureSpec& spec, const Scene& scene, const BuiltScene& built);
  void observe(const Model& model, const State& state) override;
  // Whether it has its answer (the run stage may end).
  bool answered() const { return out_.done; }
  // Called at the end of the run (the repose heaps are measured here).
  MeasureResult finish(const Model& model, const State& state);
  bool active() const { return !spec_.type.empty(); }

 private:
  void begin(const Model& model, const State& state);
  MeasureSpec spec_;
  const Scene& scene_;
  const BuiltScene& built_;
  MeasureResult out_;
  bool begun_ = false;
  int body_ = -1, wall_ = -1;
  double floor_z_ = 0, rest_ = 0, z0_ = 0;
  int phase_ = 0;
  double apex_ = -1e300, last_small_ = 0;
  double start_tilt_ = 0;
  bool have_ref_ = false;
  double ref_[3] = {0, 0, 0};
};

}  // namespace facet
