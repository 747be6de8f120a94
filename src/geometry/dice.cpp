#include "geometry/dice.h"

#include <cmath>
#include <functional>
#include <stdexcept>

#include "geometry/mass_properties.h"

namespace facet {
namespace {

double bisect(const std::function<double(double)>& f, double lo, double hi) {
  // f increasing; finds f(x) = 0.
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ConvexPolyhedron unitShape(DieKind kind) {
  std::vector<Vec3> p;
  const double phi = (1 + std::sqrt(5.0)) / 2;
  switch (kind) {
    case DieKind::D4:
      p = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
      break;
    case DieKind::D6:
      for (int i = 0; i < 8; ++i)
        p.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0});
      break;
    case DieKind::D8:
      p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
      break;
    case DieKind::D20:
      for (double a : {-1.0, 1.0})
        for (double b : {-phi, phi}) {
          p.push_back({0, a, b});
          p.push_back({a, b, 0});
          p.push_back({b, 0, a});
        }
      break;
    case DieKind::D10:
      return trapezohedron(1.0, 1.0);
  }
  return ConvexPolyhedron::fromPoints(p);
}

double volumeOf(const ConvexPolyhedron& p) {
  return polyhedronMoments(p).volume;
}

}  // namespace

const std::array<DieSpec, 5>& seedDice() {
  static const std::array<DieSpec, 5> dice = {{
      {DieKind::D4, "d4", 29, 1.05e-6, 2190},
      {DieKind::D6, "d6", 91, 3.83e-6, 1170},
      {DieKind::D8, "d8", 31, 2.57e-6, 1560},
      {DieKind::D10, "d10", 90, 2.73e-6, 1650},
      {DieKind::D20, "d20", 81, 5.02e-6, 1270},
  }};
  return dice;
}

const DieSpec& seedDie(DieKind kind) {
  for (const DieSpec& d : seedDice())
    if (d.kind == kind) return d;
  throw std::logic_error("unknown die kind");
}

ConvexPolyhedron trapezohedron(double h, double rho) {
  // Kite planarity fixes the ring heights: z0 = h (1 - cos 36deg) / (1 + cos 36deg).
  const double c = std::cos(kPi / 5);
  const double z0 = h * (1 - c) / (1 + c);
  std::vector<Vec3> p = {{0, 0, h}, {0, 0, -h}};
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * kPi * k / 5;
    p.push_back({rho * std::cos(a), rho * std::sin(a), z0});
    p.push_back({rho * std::cos(a + kPi / 5), rho * std::sin(a + kPi / 5), -z0});
  }
  return ConvexPolyhedron::fromPoints(p);
}

ConvexPolyhedron sharpDie(DieKind kind, double volume) {
  if (kind == DieKind::D10) {
    const double h = kSeedD10ApexHeight / 2;
    // Volume is proportional to rho^2 at fixed h.
    const double rho = std::sqrt(volume / volumeOf(trapezohedron(h, 1.0)));
    return trapezohedron(h, rho);
  }
  const ConvexPolyhedron u = unitShape(kind);
  return u.scaled(std::cbrt(volume / volumeOf(u)));
}

ConvexPolyhedron roundedDieCore(DieKind kind, double volume, double r) {
  if (kind == DieKind::D10) {
    const double h = kSeedD10ApexHeight / 2 - r;
    if (h <= 0) throw std::invalid_argument("d10 rounding radius exceeds half its apex height");
    const double rho = bisect(
        [&](double x) { return steinerVolume(trapezohedron(h, x), r) - volume; }, 1e-6 * h, 10 * h);
    return trapezohedron(h, rho);
  }
  const ConvexPolyhedron u = unitShape(kind);
  const double s0 = std::cbrt(volume / volumeOf(u));
  const double s =
      bisect([&](double x) { return steinerVolume(u.scaled(x), r) - volume; }, 1e-9 * s0, s0);
  return u.scaled(s);
}

}  // namespace facet
