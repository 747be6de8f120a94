#include "core/profile.h"

namespace facet {

const char* stageName(Stage s) {
  static const char* const kNames[] = {"wall motion",    "kick",        "drift",
                                       "broadphase",     "narrowphase", "manifold",
                                       "contact forces", "body forces", "guards"};
  static_assert(sizeof kNames / sizeof *kNames == kStageCount, "a name for each");
  return kNames[static_cast<int>(s)];
}

double Profile::detection() const {
  return (*this)[Stage::Broadphase] + (*this)[Stage::Narrowphase] + (*this)[Stage::Manifold];
}

double Profile::total() const {
  double t = 0;
  for (double s : seconds) t += s;
  return t;
}

Profile& Profile::operator+=(const Profile& o) {
  for (int k = 0; k < kStageCount; ++k) seconds[k] += o.seconds[k];
  steps += o.steps;
  steps_on_one_thread += o.steps_on_one_thread;
  return *this;
}

}  // namespace facet
