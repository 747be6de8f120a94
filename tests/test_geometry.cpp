// Mass properties against closed forms; the dice against the study's table.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/model.h"
#include "geometry/dice.h"
#include "geometry/mass_properties.h"

using namespace facet;
using Catch::Matchers::WithinRel;

namespace {

MassProperties sharpProps(const ConvexPolyhedron& p) {
  return massFromMoments(polyhedronMoments(p));
}
double edgeLength(const ConvexPolyhedron& p) {
  const auto& e = p.edges()[0];
  return (p.verts()[e.b] - p.verts()[e.a]).norm();
}

}  // namespace

TEST_CASE("regular solids: volume and inertia match closed forms to 1e-12", "[geometry]") {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  struct Case {
    DieKind kind;
    double vol_coef, inertia_coef;  // V = c a^3, I = c' m a^2 (about any axis through the com)
  } cases[] = {
      {DieKind::D4, 1 / (6 * std::sqrt(2.0)), 1.0 / 20},
      {DieKind::D6, 1.0, 1.0 / 6},
      {DieKind::D8, std::sqrt(2.0) / 3, 1.0 / 10},
      {DieKind::D20, 5 * (3 + std::sqrt(5.0)) / 12, phi * phi / 10},
  };
  for (const Case& c : cases) {
    const ConvexPolyhedron p = sharpDie(c.kind, 2e-6);
    const MassProperties mp = sharpProps(p);
    const double a = edgeLength(p);
    CHECK_THAT(mp.volume, WithinRel(c.vol_coef * a * a * a, 1e-12));
    for (int k = 0; k < 3; ++k)
      CHECK_THAT(mp.principalPerDensity[k], WithinRel(c.inertia_coef * mp.volume * a * a, 1e-12));
    CHECK(mp.com.norm() < 1e-15);
  }
}

TEST_CASE("a box placed off the origin and rotated: com, moments and axes come back",
          "[geometry]") {
  const Vec3 h(0.01, 0.02, 0.035);
  std::vector<Vec3> pts;
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 t(0.3, -0.2, 1.1);
  for (int i = 0; i < 8; ++i)
    pts.push_back(R * Vec3(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z()) +
                  t);
  const MassProperties mp = sharpProps(ConvexPolyhedron::fromPoints(pts));
  const double V = 8 * h.prod();
  const Vec3 a = 2 * h;
  CHECK_THAT(mp.volume, WithinRel(V, 1e-12));
  CHECK((mp.com - t).norm() < 1e-13);
  // Principal moments ascending: about the longest axis (z) smallest.
  CHECK_THAT(mp.principalPerDensity[0], WithinRel(V * (a.x() * a.x() + a.y() * a.y()) / 12, 1e-10));
  CHECK_THAT(mp.principalPerDensity[1], WithinRel(V * (a.x() * a.x() + a.z() * a.z()) / 12, 1e-10));
  CHECK_THAT(mp.principalPerDensity[2], WithinRel(V * (a.y() * a.y() + a.z() * a.z()) / 12, 1e-10));
  CHECK(std::abs(mp.principalAxes.col(0).dot(R.col(2))) > 1 - 1e-12);
  CHECK(std::abs(mp.principalAxes.col(2).dot(R.col(0))) > 1 - 1e-12);
  CHECK(mp.principalAxes.determinant() > 0);
}

TEST_CASE("mirrored vertices keep outward normals and a positive volume", "[geometry]") {
  const ConvexPolyhedron p = sharpDie(DieKind::D10, 2.73e-6);
  Mat3 mirror = Mat3::Identity();
  mirror(0, 0) = -1;
  const ConvexPolyhedron m = p.transformed(mirror, Vec3::Zero());
  CHECK_THAT(polyhedronMoments(m).volume, WithinRel(2.73e-6, 1e-12));
  for (const PolyFace& f : m.faces()) CHECK(f.offset > 0);
}

// Rounded cube by slices: each horizontal section is a rounded square whose area and second
// moment are closed forms; Gauss-Legendre along z. Independent of the 3D decomposition.
TEST_CASE("rounded cube: exact decomposition matches a slice integration to 1e-10", "[geometry]") {
  const double a = 0.0148, r = 0.001;
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i)
    pts.push_back({i & 1 ? a / 2 : -a / 2, i & 2 ? a / 2 : -a / 2, i & 4 ? a / 2 : -a / 2});
  const ConvexPolyhedron core = ConvexPolyhedron::fromPoints(pts);
  const Moments m = roundedPolyhedronMoments(core, r);
  auto section = [a](double rho, double& area, double& x2) {
    area = a * a + 4 * a * rho + kPi * rho * rho;
    x2 = a * a * a * a / 12 + 2 * a * (std::pow(a / 2 + rho, 3) - std::pow(a / 2, 3)) / 3 +
         2 * rho * a * a * a / 12 +
         4 * (a * a / 4 * kPi * rho * rho / 4 + a * rho * rho * rho / 3 +
              kPi * rho * rho * rho * rho / 16);
  };
  // 20-point Gauss-Legendre on [0, 1].
  static const double gx[10] = {0.0765265211334973, 0.2277858511416451, 0.3737060887154195,
                                0.5108670019508271, 0.6360536807265150, 0.7463319064601508,
                                0.8391169718222188, 0.9122344282513259, 0.9639719272779138,
                                0.9931285991850949};
  static const double gw[10] = {0.1527533871307258, 0.1491729864726037, 0.1420961093183820,
                                0.1316886384491766, 0.1181945319615184, 0.1019301198172404,
                                0.0832767415767048, 0.0626720483341091, 0.0406014298003869,
                                0.0176140071391521};
  double V = 0, X2 = 0, Z2 = 0;
  auto add = [&](double z, double rho, double w) {
    double A, x2;
    section(rho, A, x2);
    V += 2 * w * A;  // both halves, z and -z
    X2 += 2 * w * x2;
    Z2 += 2 * w * z * z * A;
  };
  for (int s = -1; s <= 1; s += 2)
    for (int k = 0; k < 10; ++k) {
      const double u = 0.5 + s * 0.5 * gx[k];
      add(u * a / 2, r, gw[k] * 0.5 * a / 2);
      const double th = u * kPi / 2;  // z = a/2 + r sin(th), rho = r cos(th), dz = r cos(th) dth
      add(a / 2 + r * std::sin(th), r * std::cos(th), gw[k] * 0.5 * (kPi / 2) * r * std::cos(th));
    }
  CHECK_THAT(m.volume, WithinRel(V, 1e-10));
  CHECK_THAT(m.volume, WithinRel(steinerVolume(core, r), 1e-11));
  const MassProperties mp = massFromMoments(m);
  CHECK_THAT(mp.principalPerDensity[0], WithinRel(2 * X2, 1e-10));
  CHECK_THAT(mp.inertiaPerDensity(0, 0), WithinRel(X2 + Z2, 1e-10));
}

TEST_CASE("seed dice: sharp and rounded volumes within 0.5 % of the study's table", "[geometry]") {
  for (const DieSpec& d : seedDice()) {
    INFO(d.name);
    const ConvexPolyhedron sharp = sharpDie(d.kind, d.volume);
    CHECK_THAT(polyhedronMoments(sharp).volume, WithinRel(d.volume, 0.005));
    const ConvexPolyhedron core = roundedDieCore(d.kind, d.volume, kSeedEdgeRadius);
    const Moments m = roundedPolyhedronMoments(core, kSeedEdgeRadius);
    CHECK_THAT(m.volume, WithinRel(d.volume, 0.005));
    // The decomposition agrees with Steiner's formula.
    CHECK_THAT(m.volume, WithinRel(steinerVolume(core, kSeedEdgeRadius), 1e-11));
  }
  // The d10 keeps the study's 2.21 cm apex-to-apex height.
  const ConvexPolyhedron d10 = sharpDie(DieKind::D10, 2.73e-6);
  double zmax = -1, zmin = 1;
  for (const Vec3& v : d10.verts()) zmax = std::max(zmax, v.z()), zmin = std::min(zmin, v.z());
  CHECK_THAT(zmax - zmin, WithinRel(0.0221, 1e-12));
  CHECK(d10.faces().size() == 10);
  for (const PolyFace& f : d10.faces()) CHECK(f.verts.size() == 4);  // kites, not triangles
}

TEST_CASE("a shape's body frame is principal and centred", "[geometry]") {
  const Shape s = makePolyhedron(roundedDieCore(DieKind::D10, 2.73e-6, 0.001), 0.001, "d10");
  const MassProperties mp = massFromMoments(roundedPolyhedronMoments(s.core, s.sweep_radius));
  CHECK(mp.com.norm() < 1e-14);
  const Mat3 off = mp.inertiaPerDensity - Mat3(mp.inertiaPerDensity.diagonal().asDiagonal());
  CHECK(off.norm() < 1e-12 * mp.inertiaPerDensity.norm());
}

TEST_CASE("a sphere: a point-sized core swept by r has the sphere's volume and inertia",
          "[geometry]") {
  // The vertex sectors of the rounded decomposition must tile the whole sphere.
  const double r = 0.01;
  for (DieKind kind : {DieKind::D4, DieKind::D10, DieKind::D20}) {
    const MassProperties mp = massFromMoments(
        roundedPolyhedronMoments(sharpDie(kind, 1e-6).scaled(1e-7), r));  // core ~1e-9 m
    const double V = 4.0 / 3.0 * kPi * r * r * r;
    CHECK_THAT(mp.volume, WithinRel(V, 1e-6));
    for (int k = 0; k < 3; ++k)
      CHECK_THAT(mp.principalPerDensity[k], WithinRel(0.4 * V * r * r, 1e-6));
  }
}
