// FNV-1a, 64 bits: the hash of states (stateHash), particles and checkpointed scenes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "geometry/types.h"

namespace facet {

struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  template <class T>
  void value(T v) {  // a trivially copyable value's bytes
    bytes(&v, sizeof v);
  }
  void num(double x) { value(x); }
  void vec(const Vec3& v) {
    for (int k = 0; k < 3; ++k) num(v[k]);
  }
  void text(const std::string& s) { bytes(s.data(), s.size() + 1); }  // with its end
};

}  // namespace facet
