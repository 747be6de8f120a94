#include "geometry/shape.h"

#include <algorithm>

#include "geometry/mass_properties.h"

namespace facet {

double extentAlong(const Shape& s, const Quat& q, const Vec3& n) {
  if (s.type != ShapeType::Polyhedron) return s.sweep_radius;
  const Vec3 local = q.conjugate() * n;
  double h = -1e300;
  for (const Vec3& v : s.core.verts()) h = std::max(h, v.dot(local));
  return h + s.sweep_radius;
}

Shape makeSphere(double radius, const std::string& name) {
  if (!(radius > 0)) throw ModelError("sphere '" + name + "': radius must be > 0 m");
  Shape s;
  s.name = name;
  s.type = ShapeType::Sphere;
  s.sweep_radius = radius;
  s.bounding_radius = radius;
  s.volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  const double i = 0.4 * s.volume * radius * radius;
  s.inertia_per_density = Vec3(i, i, i);
  return s;
}

Shape makeDisc(double radius, double thickness, const std::string& name) {
  if (!(radius > 0)) throw ModelError("disc '" + name + "': radius must be > 0 m");
  if (!(thickness > 0)) throw ModelError("disc '" + name + "': thickness must be > 0 m");
  Shape s = makeSphere(radius, name);
  s.type = ShapeType::Disc;
  s.volume = kPi * radius * radius * thickness;
  const double r2 = radius * radius, t2 = thickness * thickness;
  const double across = s.volume * (3 * r2 + t2) / 12;  // about x and z
  s.inertia_per_density = Vec3(across, s.volume * r2 / 2, across);
  return s;
}

Shape makePolyhedron(const ConvexPolyhedron& core, double rounding, const std::string& name,
                     Mat3* to_body_R, Vec3* to_body_c) {
  if (rounding < 0) throw ModelError("shape '" + name + "': rounding radius must be >= 0 m");
  const MassProperties mp = massFromMoments(rounding > 0 ? roundedPolyhedronMoments(core, rounding)
                                                         : polyhedronMoments(core));
  Shape s;
  s.name = name;
  s.type = ShapeType::Polyhedron;
  s.sweep_radius = rounding;
  // Keep the input axes when they are already principal (eigenvectors of a degenerate
  // tensor, such as a cube's, are otherwise arbitrary).
  const Mat3& J = mp.inertiaPerDensity;
  const bool diagonal = (J - Mat3(J.diagonal().asDiagonal())).norm() <= 1e-12 * J.norm();
  const Mat3 R = diagonal ? Mat3::Identity() : mp.principalAxes;
  s.core = core.transformed(R.transpose(), -R.transpose() * mp.com);
  s.volume = mp.volume;
  s.inertia_per_density = diagonal ? Vec3(J.diagonal()) : mp.principalPerDensity;
  s.bounding_radius = s.core.boundingRadius() + rounding;
  s.input_axes = R;
  s.input_com = mp.com;
  if (to_body_R) *to_body_R = R;
  if (to_body_c) *to_body_c = mp.com;
  return s;
}

Shape makePlane(const std::string& name) {
  Shape s;
  s.name = name;
  s.type = ShapeType::Plane;
  return s;
}

Shape makeBox(const Vec3& h, const std::string& name) {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i)
    p.push_back({i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z()});
  Shape s;
  s.name = name;
  s.type = ShapeType::Polyhedron;
  s.core = ConvexPolyhedron::fromPoints(p);
  s.bounding_radius = h.norm();
  return s;
}

Shape makeTriangle(const Vec3& a, const Vec3& b, const Vec3& c, const std::string& name) {
  const Vec3 g = (a + b + c) / 3;
  Shape s;
  s.name = name;
  s.type = ShapeType::Polyhedron;
  s.thin = true;
  s.core = flatPolygon({a - g, b - g, c - g});
  s.bounding_radius = s.core.boundingRadius();
  return s;
}

}  // namespace facet
