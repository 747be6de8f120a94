#include "geometry/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace facet {
namespace {

// Moments of the tetrahedron (0, a, b, c).
void addTet(Moments& m, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double v = a.dot(b.cross(c)) / 6.0;
  const Vec3 s = a + b + c;
  m.volume += v;
  m.first += v * s / 4.0;
  m.second +=
      v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
}

// Surface integrals of 1, x, x x^T over a planar polygon (fan triangulation).
void faceIntegrals(const ConvexPolyhedron& p, const PolyFace& f, double& area, Vec3& m1, Mat3& m2) {
  area = 0;
  m1.setZero();
  m2.setZero();
  const Vec3& a = p.verts()[f.verts[0]];
  for (size_t k = 1; k + 1 < f.verts.size(); ++k) {
    const Vec3& b = p.verts()[f.verts[k]];
    const Vec3& c = p.verts()[f.verts[k + 1]];
    const double at = 0.5 * (b - a).cross(c - a).norm();
    const Vec3 s = a + b + c;
    area += at;
    m1 += at * s / 3.0;
    m2 +=
        at / 12.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
}

// Integrals of 1, u and u u^T over the spherical triangle with unit corners (a, b, c).
void sphericalTriangle(const Vec3& a, const Vec3& b, const Vec3& c, int depth, double& w0, Vec3& w1,
                       Mat3& w2) {
  if (depth > 0) {
    const Vec3 ab = (a + b).normalized(), bc = (b + c).normalized(), ca = (c + a).normalized();
    sphericalTriangle(a, ab, ca, depth - 1, w0, w1, w2);
    sphericalTriangle(ab, b, bc, depth - 1, w0, w1, w2);
    sphericalTriangle(ca, bc, c, depth - 1, w0, w1, w2);
    sphericalTriangle(ab, bc, ca, depth - 1, w0, w1, w2);
    return;
  }
  // Gnomonic map of the flat triangle (a, b, c) onto the sphere: dOmega = (p.N) dA / |p|^3.
  static const double g[7][3] = {{1.0 / 3, 1.0 / 3, 0.225},
                                 {0.0597158717, 0.4701420641, 0.1323941527},
                                 {0.4701420641, 0.0597158717, 0.1323941527},
                                 {0.4701420641, 0.4701420641, 0.1323941527},
                                 {0.7974269853, 0.1012865073, 0.1259391805},
                                 {0.1012865073, 0.7974269853, 0.1259391805},
                                 {0.1012865073, 0.1012865073, 0.1259391805}};
  const Vec3 cr = (b - a).cross(c - a);
  const double area = 0.5 * cr.norm();
  if (area <= 0) return;
  const Vec3 nrm = cr / (2 * area);
  for (const auto& q : g) {
    const Vec3 p = a + q[0] * (b - a) + q[1] * (c - a);
    const double r = p.norm();
    const double jac = std::abs(p.dot(nrm)) / (r * r * r);
    const double w = q[2] * area * jac;
    const Vec3 u = p / r;
    w0 += w;
    w1 += w * u;
    w2 += w * u * u.transpose();
  }
}

}  // namespace

Moments polyhedronMoments(const ConvexPolyhedron& p) {
  Moments m;
  for (const PolyFace& f : p.faces()) {
    const Vec3& a = p.verts()[f.verts[0]];
    for (size_t k = 1; k + 1 < f.verts.size(); ++k)
      addTet(m, a, p.verts()[f.verts[k]], p.verts()[f.verts[k + 1]]);
  }
  return m;
}

Moments roundedPolyhedronMoments(const ConvexPolyhedron& core, double r) {
  Moments m = polyhedronMoments(core);
  if (r <= 0) return m;
  // Face prisms: x = y + h n, y on the face, 0 <= h <= r.
  for (const PolyFace& f : core.faces()) {
    double area;
    Vec3 f1;
    Mat3 f2;
    faceIntegrals(core, f, area, f1, f2);
    const Vec3& n = f.normal;
    m.volume += area * r;
    m.first += f1 * r + n * area * r * r / 2;
    m.second += f2 * r + (f1 * n.transpose() + n * f1.transpose()) * r * r / 2 +
                n * n.transpose() * area * r * r * r / 3;
  }
  // Edge wedges: x = p0 + s t + rho (cos phi e1 + sin phi e2).
  const double A = r * r / 2, B = r * r * r / 3, C = r * r * r * r / 4;
  for (const PolyEdge& e : core.edges()) {
    const Vec3 p0 = core.verts()[e.a];
    const Vec3 d = core.verts()[e.b] - p0;
    const double len = d.norm();
    const Vec3 t = d / len;
    const Vec3 e1 = core.faces()[e.face0].normal;
    const Vec3 n2 = core.faces()[e.face1].normal;
    const double th = std::acos(std::clamp(e1.dot(n2), -1.0, 1.0));
    if (th <= 0) continue;
    const Vec3 e2 = (n2 - e1 * e1.dot(n2)).normalized();
    const Vec3 U1 = e1 * std::sin(th) + e2 * (1 - std::cos(th));
    const Mat3 U2 = e1 * e1.transpose() * (th / 2 + std::sin(2 * th) / 4) +
                    e2 * e2.transpose() * (th / 2 - std::sin(2 * th) / 4) +
                    (e1 * e2.transpose() + e2 * e1.transpose()) * (std::sin(th) * std::sin(th) / 2);
    m.volume += len * th * A;
    m.first += p0 * len * th * A + t * (len * len / 2) * th * A + U1 * len * B;
    m.second += p0 * p0.transpose() * len * th * A +
                (p0 * t.transpose() + t * p0.transpose()) * (len * len / 2) * th * A +
                t * t.transpose() * (len * len * len / 3) * th * A +
                (p0 * U1.transpose() + U1 * p0.transpose()) * len * B +
                (t * U1.transpose() + U1 * t.transpose()) * (len * len / 2) * B + U2 * len * C;
  }
  // Vertex sectors over the spherical polygon of adjacent face normals.
  for (int v = 0; v < static_cast<int>(core.verts().size()); ++v) {
    const auto& fs = core.vertexFaces(v);
    double w0 = 0;
    Vec3 w1 = Vec3::Zero();
    Mat3 w2 = Mat3::Zero();
    const Vec3 n0 = core.faces()[fs[0]].normal;
    for (size_t k = 1; k + 1 < fs.size(); ++k)
      sphericalTriangle(n0, core.faces()[fs[k]].normal, core.faces()[fs[k + 1]].normal, 6, w0, w1,
                        w2);
    const Vec3 p = core.verts()[v];
    const double vol = w0 * r * r * r / 3;
    const Vec3 c1 = w1 * r * r * r * r / 4;
    const Mat3 c2 = w2 * r * r * r * r * r / 5;
    m.volume += vol;
    m.first += p * vol + c1;
    m.second += p * p.transpose() * vol + p * c1.transpose() + c1 * p.transpose() + c2;
  }
  return m;
}

MassProperties massFromMoments(const Moments& m) {
  MassProperties mp;
  mp.volume = m.volume;
  mp.com = m.first / m.volume;
  const Mat3 c = m.second - m.volume * mp.com * mp.com.transpose();
  mp.inertiaPerDensity = Mat3::Identity() * c.trace() - c;
  Eigen::SelfAdjointEigenSolver<Mat3> es(mp.inertiaPerDensity);
  mp.principalPerDensity = es.eigenvalues();
  mp.principalAxes = es.eigenvectors();
  if (mp.principalAxes.determinant() < 0) mp.principalAxes.col(2) *= -1;
  return mp;
}

double steinerVolume(const ConvexPolyhedron& core, double r) {
  return polyhedronMoments(core).volume + core.surfaceArea() * r +
         core.meanCurvatureIntegral() * r * r + 4.0 / 3.0 * kPi * r * r * r;
}

}  // namespace facet
