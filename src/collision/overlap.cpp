#include "collision/overlap.h"

#include <algorithm>
#include <cmath>

namespace facet {
namespace {

using Polygon = std::vector<Vec3>;

// Sutherland-Hodgman: the part of convex polygon `in` with n . x <= d (points within `eps`
// of the plane count as inside).
void clip(const Polygon& in, const Vec3& n, double d, double eps, Polygon& out) {
  out.clear();
  const size_t k = in.size();
  for (size_t i = 0; i < k; ++i) {
    const Vec3& p = in[i];
    const Vec3& q = in[(i + 1) % k];
    const double dp = n.dot(p) - d, dq = n.dot(q) - d;
    const bool pin = dp <= eps, qin = dq <= eps;
    if (pin) out.push_back(p);
    if (pin != qin && std::abs(dp - dq) > 0) {
      const double t = dp / (dp - dq);
      if (t > 0 && t < 1) out.push_back(p + t * (q - p));
    }
  }
}

// Signed distances of a solid's vertices from another's face planes, n . x - d (m): row v,
// column j, and each column's least and greatest.
struct Distances {
  std::vector<double> d, lo, hi;
  size_t cols = 0;
  void fill(const PosedPolyhedron& a, const Vec3* n, const double* off, size_t planes) {
    cols = planes;
    d.resize(a.verts.size() * planes);
    lo.assign(planes, 1e300);
    hi.assign(planes, -1e300);
    for (size_t v = 0; v < a.verts.size(); ++v)
      for (size_t j = 0; j < planes; ++j) {
        const double x = n[j].dot(a.verts[v]) - off[j];
        d[v * planes + j] = x;
        lo[j] = std::min(lo[j], x), hi[j] = std::max(hi[j], x);
      }
  }
  double at(size_t v, size_t j) const { return d[v * cols + j]; }
  // The largest over the planes of the least over the vertices: > 0 when a plane has every
  // vertex beyond it (by at least that much, m).
  double separation() const {
    double best = -1e300;
    for (double x : lo) best = std::max(best, x);
    return best;
  }
};

// The overlap's boundary pieces (planar, counter-clockwise seen from outside), then their
// integrals: the vector area and moment of each side's pieces, and the volume and first
// moment from tetrahedra to a point among them (so that the digits survive far from the
// origin). The pieces lie in one flat list per side (piece k: verts[start[k] .. start[k+1])),
// kept per thread from call to call so that no call allocates once they have grown.
struct Accumulator {
  struct Side {
    std::vector<Vec3> verts;
    std::vector<int> start{0};
    void clear() {
      verts.clear();
      start.assign(1, 0);
    }
    void add(const Polygon& p) {
      verts.insert(verts.end(), p.begin(), p.end());
      start.push_back(static_cast<int>(verts.size()));
    }
  };
  Side side[2];  // of a's boundary, of b's
  Polygon poly, tmp;
  Distances a_to_b, b_to_a;  // each solid's vertices from the other's planes (clipFaces)
  std::vector<int> planes;   // the other's planes that can clip a solid (clipFaces)

  void clear() { side[0].clear(), side[1].clear(); }

  void sum(Overlap& o) const {
    Vec3 ref = Vec3::Zero();
    int n = 0;
    for (const Side& sd : side)
      for (const Vec3& x : sd.verts) ref += x, ++n;
    if (n == 0) return;
    ref /= n;
    double volume = 0;
    Vec3 first = Vec3::Zero();
    for (int s = 0; s < 2; ++s) {
      Vec3& S = s == 0 ? o.area_a : o.area_b;
      Vec3& M = s == 0 ? o.moment_a : o.moment_b;
      const Side& sd = side[s];
      for (size_t k = 0; k + 1 < sd.start.size(); ++k) {
        const Vec3* p = sd.verts.data() + sd.start[k];
        const int m = sd.start[k + 1] - sd.start[k];
        ++o.pieces;
        for (int i = 1; i + 1 < m; ++i) {
          const Vec3 a = p[0] - ref, b = p[i] - ref, c = p[i + 1] - ref;
          const Vec3 area = 0.5 * (b - a).cross(c - a);
          S += area;
          M += ((p[0] + p[i] + p[i + 1]) / 3).cross(area);
          const double v = a.dot(b.cross(c)) / 6;
          volume += v;
          first += v * (a + b + c) / 4;
        }
      }
    }
    if (volume > 0) {
      o.volume = volume;
      o.centroid = ref + first / volume;
    }
  }
};

Accumulator& scratch() {
  thread_local Accumulator acc;
  acc.clear();
  return acc;
}

double scaleOf(const PosedPolyhedron& p) {
  double r = 0;
  for (const Vec3& v : p.verts) r = std::max(r, v.cwiseAbs().maxCoeff());
  return std::max(r, 1e-300);
}

// The faces of `a` clipped to the planes of `b` (skipping a's faces that lie in one of b's
// planes with b's outward normal when `skip_shared`). With the distance tables (`a_to_b`:
// a's vertices from b's planes; `b_to_a`: b's vertices from a's planes, or none for a
// half-space), work that cannot change the result is not done: a face of a whose plane b
// does not cross holds no piece; a plane of b with all of a inside it clips nothing; a face
// wholly outside one plane is dropped without clipping (clipping would leave nothing of it);
// and a face is tested whole against a plane from the table until its first cut. Without
// them, the first implementation's order of work (the benchmark's baseline); both give the
// same pieces, bit for bit (tests/test_overlap.cpp).
void clipFaces(const PosedPolyhedron& a, const Vec3* bn, const double* bd, size_t nb, double eps,
               bool skip_shared, const Distances* a_to_b, const Distances* b_to_a, Accumulator& acc,
               Accumulator::Side& pieces) {
  Polygon &poly = acc.poly, &tmp = acc.tmp;
  const auto& faces = a.core->faces();
  std::vector<int>& planes = acc.planes;
  planes.clear();
  for (size_t j = 0; j < nb; ++j)
    if (!a_to_b || a_to_b->hi[j] > eps) planes.push_back(static_cast<int>(j));
  const double margin = 1e3 * eps;  // b clear of a face's plane by more than round-off
  for (size_t f = 0; f < faces.size(); ++f) {
    // b on one side of this face's plane: the face cannot meet it.
    if (b_to_a && (b_to_a->lo[f] > margin || b_to_a->hi[f] < -margin)) continue;
    if (skip_shared) {
      bool shared = false;
      for (size_t j = 0; j < nb && !shared; ++j)
        shared = a.normals[f].dot(bn[j]) > 1 - 1e-12 && std::abs(a.offsets[f] - bd[j]) <= eps;
      if (shared) continue;
    }
    const std::vector<int>& fv = faces[f].verts;
    if (a_to_b) {
      bool outside = false;
      for (size_t k = 0; k < planes.size() && !outside; ++k) {
        outside = true;
        for (int v : fv) outside = outside && a_to_b->at(v, planes[k]) > eps;
      }
      if (outside) continue;
    }
    poly.clear();
    for (int v : fv) poly.push_back(a.verts[v]);
    bool cut = false;  // poly is no longer the face itself
    for (size_t k = 0; k < planes.size() && poly.size() >= 3; ++k) {
      const size_t j = planes[k];
      // Whole polygon inside this plane: nothing to clip.
      bool inside = true;
      if (a_to_b && !cut)
        for (int v : fv) inside = inside && a_to_b->at(v, j) <= eps;
      else
        for (const Vec3& p : poly) inside = inside && bn[j].dot(p) - bd[j] <= eps;
      if (inside) continue;
      clip(poly, bn[j], bd[j], eps, tmp);
      poly.swap(tmp);
      cut = true;
    }
    if (poly.size() >= 3) pieces.add(poly);
  }
}

Overlap finish(const Accumulator& acc) {
  Overlap o;
  acc.sum(o);
  return o.volume > 0 ? o : Overlap{};
}

}  // namespace

Overlap polyhedronOverlap(const PosedPolyhedron& a, const PosedPolyhedron& b, bool prefilter,
                          double* gap) {
  const double eps = 1e-12 * std::max(scaleOf(a), scaleOf(b));
  Accumulator& acc = scratch();
  const Distances *ab = nullptr, *ba = nullptr;
  if (prefilter) {
    acc.a_to_b.fill(a, b.normals.data(), b.offsets.data(), b.normals.size());
    acc.b_to_a.fill(b, a.normals.data(), a.offsets.data(), a.normals.size());
    ab = &acc.a_to_b, ba = &acc.b_to_a;
    // A face plane of either with the other wholly beyond it, clear of round-off: apart by
    // at least that distance, and the clipping would find nothing.
    const double sep = std::max(acc.b_to_a.separation(), acc.a_to_b.separation());
    if (sep > 1e3 * eps) {
      if (gap) *gap = sep;
      return Overlap{};
    }
  }
  clipFaces(a, b.normals.data(), b.offsets.data(), b.normals.size(), eps, false, ab, ba, acc,
            acc.side[0]);
  clipFaces(b, a.normals.data(), a.offsets.data(), a.normals.size(), eps, true, ba, ab, acc,
            acc.side[1]);
  return finish(acc);
}

Overlap halfSpaceOverlap(const PosedPolyhedron& a, const Vec3& n, double offset) {
  const double eps = 1e-12 * scaleOf(a);
  Accumulator& acc = scratch();
  acc.a_to_b.fill(a, &n, &offset, 1);
  if (acc.a_to_b.separation() > 1e3 * eps) return Overlap{};  // wholly outside the wall
  clipFaces(a, &n, &offset, 1, eps, false, &acc.a_to_b, nullptr, acc, acc.side[0]);
  // The wall's piece inside A: A cut by the plane, a convex polygon. Its corners are where
  // A's edges cross the plane (and A's vertices on it), ordered around n.
  Polygon& cut = acc.tmp;
  cut.clear();
  for (const PolyEdge& e : a.core->edges()) {
    const Vec3 &p = a.verts[e.a], &q = a.verts[e.b];
    const double dp = n.dot(p) - offset, dq = n.dot(q) - offset;
    if ((dp < 0) != (dq < 0) && std::abs(dp - dq) > 0) cut.push_back(p + dp / (dp - dq) * (q - p));
  }
  for (const Vec3& v : a.verts)
    if (std::abs(n.dot(v) - offset) <= eps) cut.push_back(v);
  if (cut.size() >= 3) {
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : cut) c += p;
    c /= static_cast<double>(cut.size());
    const Vec3 u = (cut[0] - c).normalized(), w = n.cross(u);
    std::sort(cut.begin(), cut.end(), [&](const Vec3& p, const Vec3& q) {
      return std::atan2((p - c).dot(w), (p - c).dot(u)) <
             std::atan2((q - c).dot(w), (q - c).dot(u));
    });
    acc.side[1].add(cut);  // counter-clockwise about n: B's outward normal
  }
  return finish(acc);
}

}  // namespace facet
