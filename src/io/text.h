// Numbers in messages and progress lines.
#pragma once
#include <cstdio>
#include <string>

namespace facet {

// x formatted by the printf format f ("%.4g"), for messages.
inline std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

}  // namespace facet
