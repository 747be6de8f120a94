#include "run/result.h"

#include <cmath>

namespace facet {

const char* outcomeName(Outcome o) {
  static const char* const kNames[] = {"complete",    "blocked", "stopped", "time limit",
                                       "interrupted", "blow-up", "error"};
  static_assert(sizeof kNames / sizeof *kNames == static_cast<int>(Outcome::Error) + 1,
                "a name for each");
  return kNames[static_cast<int>(o)];
}

bool RunResult::ran() const {
  return outcome == Outcome::Complete || outcome == Outcome::Blocked ||
         outcome == Outcome::Stopped || outcome == Outcome::TimeLimit;
}

SteadyFlow steadyFlow(const std::vector<CurvePoint>& curve) {
  SteadyFlow f;
  if (curve.empty()) return f;
  const double total = curve.back().mass;
  double n = 0, st = 0, sm = 0, sc = 0, stt = 0, stm = 0, stc = 0;
  for (const CurvePoint& p : curve) {
    if (total <= 0 || p.mass < 0.2 * total || p.mass > 0.8 * total) continue;
    n += 1, st += p.t, sm += p.mass, sc += p.particles, stt += p.t * p.t, stm += p.t * p.mass,
        stc += p.t * p.particles;
  }
  const double den = n * stt - st * st;
  if (n >= 3 && den > 0) {
    f.mass_rate = (n * stm - st * sm) / den;
    f.count_rate = (n * stc - st * sc) / den;
  } else if (curve.back().t > 0) {
    f.mass_rate = total / curve.back().t;
    f.count_rate = curve.back().particles / curve.back().t;
  }
  return f;
}

SteadyFlow steadyFlowPassed(const std::vector<CurvePoint>& curve) {
  std::vector<CurvePoint> c = curve;
  for (CurvePoint& p : c) p.particles = p.passed, p.mass = p.passed_mass;
  return steadyFlow(c);
}

double timeToSteady(const std::vector<CurvePoint>& c, double rate, double window, double tol) {
  if (!(rate > 0)) return -1;
  size_t i = 0;
  for (size_t j = 0; j < c.size(); ++j) {
    while (i + 1 < j && c[j].t - c[i + 1].t >= window) ++i;
    const double span = c[j].t - c[i].t;
    if (span < window - 1e-9) continue;
    const double slope = (c[j].passed_mass - c[i].passed_mass) / span;
    if (std::abs(slope - rate) <= tol * rate) return c[j].t;
  }
  return -1;
}

}  // namespace facet
