#include "contact/restitution.h"

#include <cmath>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

namespace facet {
namespace {

template <class F>
double bisectDecreasing(F f, double target, double lo, double hi) {
  // f decreasing on [lo, hi]; returns x with f(x) = target. At most 100 halvings; once one
  // leaves the bracket as it was (the ends a double apart), every later one would too.
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double was_lo = lo, was_hi = hi;
    (f(mid) > target ? lo : hi) = mid;
    if (lo == was_lo && hi == was_hi) break;
  }
  return 0.5 * (lo + hi);
}

// End of the repulsive force in units of 1/w0.
double linearEndTime(double zeta) {
  if (zeta < 1 - 1e-9) {
    const double w = std::sqrt(1 - zeta * zeta);
    return (M_PI - std::atan2(2 * zeta * w, w * w - zeta * zeta)) / w;
  }
  if (zeta <= 1 + 1e-9) return 2.0 / zeta;
  const double W = std::sqrt(zeta * zeta - 1);
  return std::atanh(2 * zeta * W / (zeta * zeta + W * W)) / W;
}

}  // namespace

double linearRestitution(double zeta) {
  if (zeta < 0) throw std::invalid_argument("damping ratio must be >= 0");
  if (zeta == 0) return 1.0;
  return std::exp(-zeta * linearEndTime(zeta));
}

double linearDampingRatio(double e) {
  if (!(e > 0 && e <= 1)) throw std::invalid_argument("restitution must be in (0, 1]");
  if (e == 1) return 0;
  return bisectDecreasing(linearRestitution, e, 0.0, 50.0);
}

double linearContactTime(double zeta, double k, double m) {
  return linearEndTime(zeta) / std::sqrt(k / m);
}

double linearPeakOverlap(double zeta, double k, double m, double v0) {
  const double w0 = std::sqrt(k / m);
  const double g = zeta * w0;
  if (zeta < 1 - 1e-9) {
    const double w = w0 * std::sqrt(1 - zeta * zeta);
    const double tm = std::atan2(w, g) / w;
    return v0 / w * std::exp(-g * tm) * std::sin(w * tm);
  }
  if (zeta <= 1 + 1e-9) return v0 / (g * std::exp(1.0));
  const double W = w0 * std::sqrt(zeta * zeta - 1);
  const double tm = std::atanh(W / g) / W;
  return v0 / W * std::exp(-g * tm) * std::sinh(W * tm);
}

double hertzRestitution(double a) {
  // x'' = -x^1.5 - a x^0.25 x', x(0) = 0, x'(0) = 1; contact ends when the force reaches 0.
  auto acc = [a](double x, double v) {
    if (x <= 0) return 0.0;
    const double f = std::pow(x, 1.5) + a * std::pow(x, 0.25) * v;
    return f > 0 ? -f : 0.0;
  };
  const double h = 5e-4;
  double x = 0, v = 1;
  for (int i = 0; i < 40000; ++i) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (v < 0 && (x <= 0 || acc(x, v) == 0.0)) break;
  }
  return -v;
}

double hertzDampingFactor(double e) {
  if (!(e > 0 && e <= 1)) throw std::invalid_argument("restitution must be in (0, 1]");
  if (e == 1) return 0;
  // Each inversion integrates the impact some sixty times (about 0.2 s); a scene asks for the
  // same few restitutions for each pair of materials, so each is worked out once.
  static std::mutex lock;
  static std::vector<std::pair<double, double>> known;  // (e, damping factor)
  {
    const std::lock_guard<std::mutex> hold(lock);
    for (const auto& [k, a] : known)
      if (k == e) return a;
  }
  const double a = bisectDecreasing(hertzRestitution, e, 0.0, 20.0);
  const std::lock_guard<std::mutex> hold(lock);
  known.emplace_back(e, a);
  return a;
}

}  // namespace facet
