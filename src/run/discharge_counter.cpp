#include "run/discharge_counter.h"

#include <algorithm>
#include <cmath>

#include "scene/scene.h"

namespace facet {

DischargeCounter::DischargeCounter(const Scene& scene, const BuiltScene& built, double open_time,
                                   double now, int discharged, double mass)
    : scene_(scene),
      built_(built),
      open_time_(open_time),
      last_out_(std::max(open_time, now)),
      next_sample_(now),
      discharged_(discharged),
      mass_(mass) {}

void DischargeCounter::sample(double t) {
  curve_.push_back({t - open_time_, discharged_, mass_, mass_ / built_.total_mass});
}

DischargeCounter::Verdict DischargeCounter::update(double t, const std::vector<Vec3>& x,
                                                   const std::function<bool(int)>& active,
                                                   const std::function<void(int)>& remove) {
  // A particle below the orifice is on its way out: the blockage clock waits for it.
  bool in_transit = false;
  remaining_ = 0;
  for (int i : built_.particles) {
    if (!active(i)) continue;
    const double z = x[i].z();
    if (z < built_.exit_z) {
      remove(i);
      ++discharged_;
      mass_ += built_.model.bodies[i].mass;
      last_out_ = t;
      continue;
    }
    ++remaining_;
    if (z < 0) in_transit = true;
  }
  if (in_transit) last_out_ = t;
  if (t >= next_sample_ - 1e-12) {
    sample(t);
    next_sample_ += scene_.output.curve_interval;
  }
  if (remaining_ == 0) return Verdict::Empty;
  if (t - last_out_ < scene_.discharge.blocked_after) return Verdict::Flowing;
  // Blocked (an arch: particles rest over the opening), or the flow has ended with the rest
  // in dead zones beside it (a flat-bottomed hopper).
  over_ = 0;
  for (int i : built_.particles)
    if (active(i) && std::abs(x[i].x()) < 0.5 * scene_.hopper.orifice) ++over_;
  return over_ > 0 ? Verdict::Blocked : Verdict::Stopped;
}

}  // namespace facet
