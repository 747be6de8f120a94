#include "core/profile.h"

namespace facet {

const char* stageName(Stage s) {
  switch (s) {
    case Stage::WallMotion:
      return "wall motion";
    case Stage::Kick:
      return "kick";
    case Stage::Drift:
      return "drift";
    case Stage::Broadphase:
      return "broadphase";
    case Stage::Narrowphase:
      return "narrowphase";
    case Stage::Manifold:
      return "manifold";
    case Stage::ContactForces:
      return "contact forces";
    case Stage::BodyForces:
      return "body forces";
    case Stage::Guards:
      return "guards";
    case Stage::Count:
      break;
  }
  return "?";
}

double Profile::detection() const {
  return (*this)[Stage::Broadphase] + (*this)[Stage::Narrowphase] + (*this)[Stage::Manifold];
}

double Profile::total() const {
  double t = 0;
  for (double s : seconds) t += s;
  return t;
}

}  // namespace facet
