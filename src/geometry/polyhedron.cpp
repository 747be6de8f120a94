#include "geometry/polyhedron.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "geometry/hull.h"

namespace facet {

ConvexPolyhedron ConvexPolyhedron::fromPoints(const std::vector<Vec3>& points, double rel_tol,
                                              int max_vertices) {
  HullResult h = convexHull(points, rel_tol, max_vertices);
  ConvexPolyhedron p;
  p.verts_ = h.verts;
  for (const HullFace& f : h.faces) p.faces_.push_back({f.verts, f.normal, f.offset});
  p.build();
  return p;
}

void ConvexPolyhedron::build() {
  // Recompute each face's plane from its vertices (Newell's method) for accuracy.
  for (PolyFace& f : faces_) {
    Vec3 n = Vec3::Zero(), c = Vec3::Zero();
    const size_t m = f.verts.size();
    for (size_t k = 0; k < m; ++k) {
      const Vec3& a = verts_[f.verts[k]];
      const Vec3& b = verts_[f.verts[(k + 1) % m]];
      n += a.cross(b);
      c += a;
    }
    f.normal = n.normalized();
    f.offset = f.normal.dot(c / static_cast<double>(m));
  }
  centroid_.setZero();
  for (const Vec3& v : verts_) centroid_ += v;
  if (!verts_.empty()) centroid_ /= static_cast<double>(verts_.size());
  vertexBound_ = 0;
  for (const Vec3& v : verts_) vertexBound_ = std::max(vertexBound_, (v - centroid_).norm());
  edges_.clear();
  std::map<std::pair<int, int>, int> half;  // directed edge -> face
  for (int fi = 0; fi < static_cast<int>(faces_.size()); ++fi) {
    const auto& vs = faces_[fi].verts;
    for (size_t k = 0; k < vs.size(); ++k) half[{vs[k], vs[(k + 1) % vs.size()]}] = fi;
  }
  for (const auto& [e, f] : half) {
    if (e.first < e.second) {
      auto tw = half.find({e.second, e.first});
      edges_.push_back({e.first, e.second, f, tw == half.end() ? f : tw->second});
    }
  }
  std::map<std::pair<int, int>, int> edgeIndex;
  for (int ei = 0; ei < static_cast<int>(edges_.size()); ++ei)
    edgeIndex[{edges_[ei].a, edges_[ei].b}] = ei;
  faceEdges_.assign(faces_.size(), {});
  for (size_t fi = 0; fi < faces_.size(); ++fi) {
    const auto& vs = faces_[fi].verts;
    for (size_t k = 0; k < vs.size(); ++k) {
      const int a = vs[k], b = vs[(k + 1) % vs.size()];
      faceEdges_[fi].push_back(edgeIndex[{std::min(a, b), std::max(a, b)}]);
    }
  }
  // Faces around each vertex, collected in face order, then sorted by angle about the
  // vertex's mean normal.
  std::vector<std::vector<int>> around(verts_.size());
  for (int fi = 0; fi < static_cast<int>(faces_.size()); ++fi)
    for (int v : faces_[fi].verts)
      if (around[v].empty() || around[v].back() != fi) around[v].push_back(fi);
  vertFaces_.assign(verts_.size(), {});
  for (int v = 0; v < static_cast<int>(verts_.size()); ++v) {
    std::vector<int>& fs = around[v];
    Vec3 axis = Vec3::Zero();
    for (int fi : fs) axis += faces_[fi].normal;
    if (fs.size() < 3 || axis.norm() < 1e-12) {  // flat polygon: no normal cone to order
      vertFaces_[v] = std::move(fs);
      continue;
    }
    axis.normalize();
    Vec3 u = faces_[fs[0]].normal - axis * axis.dot(faces_[fs[0]].normal);
    if (u.norm() < 1e-12) u = axis.unitOrthogonal();
    u.normalize();
    Vec3 w = axis.cross(u);
    std::sort(fs.begin(), fs.end(), [&](int a, int b) {
      const Vec3& na = faces_[a].normal;
      const Vec3& nb = faces_[b].normal;
      return std::atan2(na.dot(w), na.dot(u)) < std::atan2(nb.dot(w), nb.dot(u));
    });
    vertFaces_[v] = std::move(fs);
  }
  vertexFaceBits_.clear();
  if (faces_.size() <= 64) {
    vertexFaceBits_.assign(verts_.size(), 0);
    for (int fi = 0; fi < static_cast<int>(faces_.size()); ++fi)
      for (int v : faces_[fi].verts) vertexFaceBits_[v] |= uint64_t(1) << fi;
  }
}

ConvexPolyhedron ConvexPolyhedron::transformed(const Mat3& R, const Vec3& t) const {
  ConvexPolyhedron p = *this;
  for (Vec3& v : p.verts_) v = R * v + t;
  if (R.determinant() < 0)
    for (PolyFace& f : p.faces_) std::reverse(f.verts.begin(), f.verts.end());
  p.build();
  return p;
}

ConvexPolyhedron ConvexPolyhedron::scaled(double s) const {
  return transformed(Mat3::Identity() * s, Vec3::Zero());
}

int ConvexPolyhedron::maxFaceVertices() const {
  size_t n = 0;
  for (const PolyFace& f : faces_) n = std::max(n, f.verts.size());
  return static_cast<int>(n);
}

ConvexPolyhedron flatPolygon(const std::vector<Vec3>& corners) {
  ConvexPolyhedron p;
  p.verts_ = corners;
  PolyFace front, back;
  for (int i = 0; i < static_cast<int>(corners.size()); ++i) front.verts.push_back(i);
  back.verts.assign(front.verts.rbegin(), front.verts.rend());
  p.faces_ = {front, back};
  p.build();
  return p;
}

double ConvexPolyhedron::boundingRadius() const {
  double r = 0;
  for (const Vec3& v : verts_) r = std::max(r, v.norm());
  return r;
}

double ConvexPolyhedron::inradius() const {
  double r = 1e300;
  for (const PolyFace& f : faces_) r = std::min(r, f.offset);
  return r;
}

double ConvexPolyhedron::faceArea(int fi) const {
  const PolyFace& f = faces_[fi];
  Vec3 n = Vec3::Zero();
  for (size_t k = 0; k < f.verts.size(); ++k)
    n += verts_[f.verts[k]].cross(verts_[f.verts[(k + 1) % f.verts.size()]]);
  return 0.5 * n.norm();
}

double ConvexPolyhedron::surfaceArea() const {
  double a = 0;
  for (int f = 0; f < static_cast<int>(faces_.size()); ++f) a += faceArea(f);
  return a;
}

double ConvexPolyhedron::meanCurvatureIntegral() const {
  double m = 0;
  for (const PolyEdge& e : edges_) {
    const double c = std::clamp(faces_[e.face0].normal.dot(faces_[e.face1].normal), -1.0, 1.0);
    m += (verts_[e.b] - verts_[e.a]).norm() * std::acos(c) / 2;
  }
  return m;
}

}  // namespace facet
