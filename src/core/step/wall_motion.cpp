// Stage: wall motion. Kinematic walls take the pose and velocity of their prescribed motion
// at state.time (static walls never move; a motion acts between its start and end times).
#include <algorithm>
#include <cmath>

#include "core/model.h"
#include "core/state.h"
#include "core/step/stages.h"

namespace facet {

void moveWalls(const Model& model, State& state) {
  const double t = state.time;
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    if (b.mobility != Mobility::Kinematic) continue;
    const Motion& m = b.motion;
    const bool on = t >= m.t_start && t < m.t_end;
    const double tc = std::clamp(t, m.t_start, m.t_end) - m.t_start;
    switch (m.type) {
      case Motion::Linear:
        state.x[i] = b.x0 + m.velocity * tc;
        state.v[i] = on ? m.velocity : Vec3::Zero();
        break;
      case Motion::Rotation: {
        const Quat r(Eigen::AngleAxisd(m.rate * tc, m.axis.normalized()));
        state.q[i] = (r * b.q0).normalized();
        state.x[i] = m.pivot + r * (b.x0 - m.pivot);
        state.w[i] = on ? Vec3(m.rate * m.axis.normalized()) : Vec3::Zero();
        state.v[i] = state.w[i].cross(state.x[i] - m.pivot);
        break;
      }
      case Motion::Sine: {
        const double ph = 2 * kPi * m.frequency * tc + m.phase;
        state.x[i] =
            b.x0 + m.axis.normalized() * (m.amplitude * (std::sin(ph) - std::sin(m.phase)));
        state.v[i] =
            on ? Vec3(m.axis.normalized() * (m.amplitude * 2 * kPi * m.frequency * std::cos(ph)))
               : Vec3::Zero();
        break;
      }
      case Motion::None:
        break;
    }
  }
}

}  // namespace facet
