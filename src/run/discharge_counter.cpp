#include "run/discharge_counter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "scene/scene.h"

namespace facet {

DischargeCounter::DischargeCounter(const Scene& scene, const BuiltScene& built, double open_time,
                                   double now, int discharged, double mass)
    : scene_(scene), built_(built), open_time_(open_time), d_mean_(meanEquivalentDiameter(built)) {
  const size_t n = built.model.bodies.size();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  k_.last_out = std::max(open_time, now);
  k_.next_sample = now;
  k_.discharged = discharged;
  k_.mass = mass;
  k_.resting = {nan, nan};
  k_.last_z.assign(n, nan);
  k_.crossed.assign(n, -1.0);
  k_.crossed_v.assign(n, Vec3::Constant(nan));
  k_.fall_z.assign(n, 0.0);
  k_.last_t = now;
  k_.passed_before = discharged;
  k_.passed_mass_before = mass;
}

void DischargeCounter::restore(const Books& books) {
  const size_t n = built_.model.bodies.size();
  if (books.last_z.size() != n || books.crossed.size() != n || books.crossed_v.size() != n ||
      books.fall_z.size() != n)
    throw std::runtime_error("a discharge counter's books of " +
                             std::to_string(books.last_z.size()) + " bodies for a scene of " +
                             std::to_string(n));
  k_ = books;
}

void DischargeCounter::finish(double t, const std::vector<Vec3>& x,
                              const std::function<bool(int)>& active, const std::vector<Vec3>* v) {
  if (v) k_.resting = restingMass(scene_, built_, d_mean_, x, *v, active);
  sample(t);
}

void DischargeCounter::sample(double t) {
  CurvePoint p{t - open_time_, k_.discharged, k_.mass, k_.mass / built_.total_mass};
  p.resting_mass = k_.resting.total;
  p.wall_layer_resting_mass = k_.resting.wall_layer;
  k_.curve.push_back(p);
}

DischargeCounter::Verdict DischargeCounter::update(double t, const std::vector<Vec3>& x,
                                                   const std::function<bool(int)>& active,
                                                   const std::function<void(int)>& remove,
                                                   const std::vector<Vec3>* v) {
  // A particle falling below the orifice is on its way out: the blockage clock waits for
  // it. One that hangs there (a cohesive particle stuck under an arch or to a wall's edge)
  // is not: falling means moving down faster than 5 % of sqrt(g d), d its bounding diameter,
  // and having dropped a quarter of d below the plane, or below where it last held the
  // clock. A particle held in a cohesive contact jitters past that speed now and then
  // without going anywhere; a falling one drops a quarter diameter in a few steps.
  bool in_transit = false;
  const double g = built_.model.options.gravity.norm();
  k_.remaining = 0;
  for (int i : built_.particles) {
    if (!active(i)) continue;
    const double z = x[i].z();
    const double z0 = k_.last_z[i];
    k_.last_z[i] = z;
    if (z >= 0) {
      k_.crossed[i] = -1;  // above the plane (again): a later crossing is the one that counts
      k_.fall_z[i] = 0;
    } else if (k_.crossed[i] <
               0) {  // crossed going down since the last update (or first seen below)
      k_.crossed[i] = z0 >= 0 && t > k_.last_t ? k_.last_t + (t - k_.last_t) * z0 / (z0 - z) : t;
      if (v) k_.crossed_v[i] = (*v)[i];
    }
    if (z < built_.exit_z) {
      remove(i);
      ++k_.discharged;
      k_.mass += built_.model.bodies[i].mass;
      k_.last_out = t;
      k_.passed.push_back({k_.crossed[i], built_.model.bodies[i].mass, i});
      continue;
    }
    ++k_.remaining;
    if (z < 0) {
      const double d = 2 * built_.model.shapes[built_.model.bodies[i].shape].bounding_radius;
      if ((!v || (*v)[i].z() < -0.05 * std::sqrt(g * d)) && z < k_.fall_z[i] - 0.25 * d) {
        in_transit = true;
        k_.fall_z[i] = z;
      }
    }
  }
  if (in_transit) k_.last_out = t;
  k_.last_t = t;
  if (t >= k_.next_sample - 1e-12) {  // the resting mass only where a curve point is taken
    if (v) k_.resting = restingMass(scene_, built_, d_mean_, x, *v, active);
    sample(t);
    k_.next_sample += scene_.output.curve_interval;
  }
  if (k_.remaining == 0) return Verdict::Empty;
  if (t - k_.last_out < scene_.discharge.blocked_after) return Verdict::Flowing;
  // Blocked (an arch: particles resting over the opening bridge it from edge to edge), or the
  // flow has ended with the rest in dead zones beside it (a flat-bottomed hopper), perhaps
  // with a particle or two perched over an edge of the opening, which bridge nothing. Each
  // particle at the opening covers its centre's x +- its bounding radius; an arch is a chain
  // of touching particles, whose covers join, from one edge to the other.
  // Without a [hopper] the opening is a round hole about the z axis: the particles over it
  // (within its radius) and their covers projected on x, a chain across the hole's diameter.
  const bool slot = scene_.hopper.enabled;
  const double half = 0.5 * (slot ? scene_.hopper.orifice : scene_.discharge.orifice);
  std::vector<std::pair<double, double>> covers;
  k_.over = 0;
  for (int i : built_.particles) {
    if (!active(i) || x[i].z() < 0) continue;
    const double r = built_.model.shapes[built_.model.bodies[i].shape].bounding_radius;
    const double off = slot ? std::abs(x[i].x()) : std::hypot(x[i].x(), x[i].y());
    if (off < half) ++k_.over;
    if (off < half + r) covers.emplace_back(x[i].x() - r, x[i].x() + r);
  }
  std::sort(covers.begin(), covers.end());
  double reach = -half;  // the opening is bridged from its left edge up to here
  for (const auto& [lo, hi] : covers)
    if (lo <= reach) reach = std::max(reach, hi);
  return k_.over > 0 && reach >= half ? Verdict::Blocked : Verdict::Stopped;
}

std::vector<CurvePoint> DischargeCounter::curve() const {
  std::vector<Passage> by_time = k_.passed;
  std::sort(by_time.begin(), by_time.end(),
            [](const Passage& a, const Passage& b) { return a.t < b.t; });
  std::vector<CurvePoint> c = k_.curve;
  size_t k = 0;
  int n = k_.passed_before;
  double m = k_.passed_mass_before;
  for (CurvePoint& p : c) {
    for (; k < by_time.size() && by_time[k].t <= p.t + open_time_ + 1e-12; ++k)
      ++n, m += by_time[k].mass;
    p.passed = n;
    p.passed_mass = m;
    p.passed_fraction = built_.total_mass > 0 ? m / built_.total_mass : 0;
  }
  return c;
}

std::vector<double> DischargeCounter::crossingTimes() const {
  std::vector<double> t(built_.model.bodies.size(), -1.0);
  for (const Passage& p : k_.passed) t[p.body] = p.t - open_time_;
  return t;
}

double DischargeCounter::firstThrough() const {
  double first = -1;
  for (const Passage& p : k_.passed)
    if (first < 0 || p.t < first) first = p.t;
  return first < 0 ? -1 : first - open_time_;
}

}  // namespace facet
