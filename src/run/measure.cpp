#include "run/measure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/model.h"
#include "core/state.h"
#include "io/text.h"
#include "scene/scene.h"

namespace facet {
Measurement::Measurement(const MeasureSpec& spec, const Scene& scene, const BuiltScene& built)
    : spec_(spec), scene_(scene), built_(built) {
  out_.expected = spec.expected;
  if (spec.type == "rebound") out_.quantity = "e";
  if (spec.type == "slide") out_.quantity = "mu";
  if (spec.type == "rollout") out_.quantity = "mu_r";
  if (spec.type == "repose") out_.quantity = "angle of repose (deg)";
}

void Measurement::begin(const Model& m, const State& st) {
  begun_ = true;
  body_ = built_.particles.empty() ? -1 : built_.particles[0];
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    const Body& b = m.bodies[i];
    if (b.mobility == Mobility::Dynamic) continue;
    if (m.shapes[b.shape].type == ShapeType::Plane && wall_ < 0 &&
        (b.q0 * Vec3::UnitZ()).z() > 0.999)
      floor_z_ = b.x0.z(), wall_ = static_cast<int>(i);
    if (spec_.type == "slide" && b.motion.type == Motion::Rotation) wall_ = static_cast<int>(i);
  }
  if (body_ < 0) return;
  const Shape& s = m.shapes[m.bodies[body_].shape];
  rest_ = extentAlong(s, st.q[body_], Vec3(0, 0, -1));  // centre above its lowest point
  z0_ = st.x[body_].z();
  if (spec_.type == "slide" && wall_ >= 0)
    start_tilt_ = std::acos(std::clamp((m.bodies[wall_].q0 * Vec3::UnitZ()).z(), -1.0, 1.0));
}

void Measurement::observe(const Model& model, const State& st) {
  if (!active() || out_.done) return;
  if (!begun_) begin(model, st);
  if (body_ < 0 || wall_ < 0) return;
  const Vec3& x = st.x[body_];
  const Vec3& v = st.v[body_];
  if (spec_.type == "rebound") {
    // Falling (phase 0) until the first contact turns the velocity up, then rising to the apex.
    if (phase_ == 0 && v.z() > 0) phase_ = 1;
    if (phase_ == 1) {
      apex_ = std::max(apex_, x.z());
      if (v.z() < 0) {
        const double h0 = z0_ - floor_z_ - rest_, h1 = apex_ - floor_z_ - rest_;
        out_.quantity = "e";
        out_.value = std::sqrt(std::max(0.0, h1) / h0);
        out_.detail = "dropped from h0 = " + fmt("%.4g", h0) +
                      " m, rebounded to h1 = " + fmt("%.4g", h1) +
                      " m (heights of the centre above its resting height); "
                      "e = sqrt(h1 / h0)";
        out_.done = true;
      }
    }
  } else if (spec_.type == "slide") {
    const Body& w = model.bodies[wall_];
    const double t = st.time;
    if (t < w.motion.t_start) return;
    // Position in the tilting plane's frame; its in-plane change from the start of tilting.
    const Vec3 p = st.q[wall_].conjugate() * (x - st.x[wall_]);
    if (!have_ref_) {
      ref_[0] = p.x(), ref_[1] = p.y(), have_ref_ = true;
      last_small_ = t;
    }
    const double disp = std::hypot(p.x() - ref_[0], p.y() - ref_[1]);
    if (disp < spec_.slide_onset) last_small_ = t;
    if (disp > 1e-3) {
      const double tilt =
          start_tilt_ + w.motion.rate * (std::min(last_small_, w.motion.t_end) - w.motion.t_start);
      out_.quantity = "mu";
      out_.value = std::tan(std::abs(tilt));
      out_.detail = "the plane tilts from " + fmt("%.3f", start_tilt_ * 180 / kPi) + " deg at " +
                    fmt("%.3g", w.motion.rate) + " rad/s; the particle had slid " +
                    fmt("%.2g", spec_.slide_onset) + " m at " +
                    fmt("%.3f", std::abs(tilt) * 180 / kPi) + " deg; mu = tan(theta)";
      out_.done = true;
    }
  } else if (spec_.type == "rollout") {
    const double r = rest_;
    const bool onFlat = x.x() > spec_.ramp_foot_x + r && x.z() - floor_z_ - r < 1e-3;
    if (onFlat && v.norm() < 1e-3) {
      const double h = z0_ - floor_z_ - r, D = x.x() - spec_.ramp_foot_x;
      out_.quantity = "mu_r";
      out_.value = h / D;
      out_.detail = "released at drop height h = " + fmt("%.4g", h) +
                    " m, stopped D = " + fmt("%.4g", D) + " m past the ramp's foot; mu_r = h / D";
      if (spec_.ramp_angle_deg > 0) {
        // Rolling resistance also acts on the ramp: m g h = mu_r m g (D + h / tan(theta)).
        const double th = spec_.ramp_angle_deg * kPi / 180;
        out_.corrected = h / (D + h / std::tan(th));
        out_.detail += "; counting the ramp's own rolling loss, h / (D + h / tan theta) = " +
                       fmt("%.4g", out_.corrected);
      }
      out_.done = true;
    }
  }
}

MeasureResult Measurement::finish(const Model& m, const State& st) {
  if (!active()) return out_;
  if (!begun_) begin(m, st);
  if (spec_.type == "repose" && scene_.hopper.enabled) {
    // The heaps on both sides of the orifice: the tops of the particles left, in bins one
    // particle wide, fitted with a line from the orifice's edge to the side wall.
    const HopperSpec& h = scene_.hopper;
    double d = 0;
    int n = 0;
    for (int i : built_.particles) d += 2 * m.shapes[m.bodies[i].shape].bounding_radius, ++n;
    d /= std::max(1, n);
    const double lo = 0.5 * h.orifice + 0.5 * d, hi = 0.5 * h.width - 0.5 * d;
    const int bins = std::max(2, static_cast<int>((hi - lo) / d));
    std::vector<double> angles;
    for (int side : {-1, 1}) {
      std::vector<double> top(bins, -1e300);
      for (int i : built_.particles) {
        if (!st.active[i]) continue;
        const Vec3& x = st.x[i];
        const double u = side * x.x();
        if (u < lo || u >= hi) continue;
        const int k = std::min(bins - 1, static_cast<int>((u - lo) / (hi - lo) * bins));
        top[k] = std::max(top[k], x.z() + m.shapes[m.bodies[i].shape].bounding_radius);
      }
      double sn = 0, su = 0, sz = 0, suu = 0, suz = 0;
      for (int k = 0; k < bins; ++k) {
        if (top[k] < -1e299) continue;
        const double u = lo + (k + 0.5) * (hi - lo) / bins;
        sn += 1, su += u, sz += top[k], suu += u * u, suz += u * top[k];
      }
      const double den = sn * suu - su * su;
      if (sn >= 3 && den > 0) angles.push_back(std::atan((sn * suz - su * sz) / den) * 180 / kPi);
    }
    out_.quantity = "angle of repose (deg)";
    if (angles.empty()) {
      out_.detail = "no heaps left to measure";
    } else {
      double a = 0;
      for (double x : angles) a += x;
      out_.value = a / angles.size();
      out_.detail = "slope of the particles' tops from the orifice's edge to the side walls";
      for (size_t k = 0; k < angles.size(); ++k)
        out_.detail += (k ? ", " : ": ") + fmt("%.1f", angles[k]) + " deg";
      out_.done = true;
    }
  }
  return out_;
}

}  // namespace facet
