#include "core/state.h"

#include <algorithm>
#include <cstdio>

#include "core/model.h"

namespace facet {
namespace {

struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  void num(double x) { bytes(&x, sizeof x); }
  void vec(const Vec3& v) {
    for (int k = 0; k < 3; ++k) num(v[k]);
  }
};

}  // namespace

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
  std::vector<uint64_t> keys;
  for (const auto& kv : s.history) keys.push_back(kv.first);
  std::sort(keys.begin(), keys.end());
  for (uint64_t k : keys) {
    f.bytes(&k, sizeof k);
    f.vec(s.history.at(k).tangential);
    f.vec(s.history.at(k).rolling);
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
