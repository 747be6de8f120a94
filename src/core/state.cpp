#include "core/state.h"

#include <algorithm>
#include <cstdio>

#include "core/fnv.h"
#include "core/model.h"

namespace facet {

uint64_t stateHash(const State& s) {
  Fnv f;
  f.num(s.time);
  f.bytes(&s.step, sizeof s.step);
  for (size_t i = 0; i < s.x.size(); ++i) {
    f.vec(s.x[i]);
    f.num(s.q[i].w()), f.num(s.q[i].x()), f.num(s.q[i].y()), f.num(s.q[i].z());
    f.vec(s.v[i]);
    f.vec(s.L[i]);
    f.bytes(&s.active[i], 1);
  }
  for (const SpringEntry& e : s.history) {  // in key order
    f.bytes(&e.key, sizeof e.key);
    f.vec(e.spring.tangential);
    f.vec(e.spring.rolling);
  }
  return f.h;
}

uint64_t particleFingerprint(const Model& model) {
  Fnv f;
  const auto rounded = [&](double x) {
    char buf[32];
    const int n = std::snprintf(buf, sizeof buf, "%.9g", x);
    f.bytes(buf, static_cast<size_t>(n));
  };
  for (const Body& b : model.bodies) {
    if (b.mobility != Mobility::Dynamic) continue;
    const Shape& s = model.shapes[b.shape];
    const int type = static_cast<int>(s.type);
    const int corners = static_cast<int>(s.core.verts().size());
    f.bytes(&type, sizeof type);
    f.bytes(&corners, sizeof corners);
    rounded(s.volume);
    rounded(s.sweep_radius);
    rounded(b.mass);
  }
  return f.h;
}

}  // namespace facet
