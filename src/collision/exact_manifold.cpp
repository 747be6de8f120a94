#include "collision/exact_manifold.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facet {

void posePolyhedron(const ConvexPolyhedron& core, double radius, const Quat& q, const Vec3& x,
                    PosedPolyhedron& out) {
  out.core = &core;
  out.radius = radius;
  const Mat3 R = q.toRotationMatrix();
  const auto& vs = core.verts();
  out.verts.resize(vs.size());
  for (size_t i = 0; i < vs.size(); ++i) out.verts[i] = R * vs[i] + x;
  out.centre = R * core.vertexCentroid() + x;
  out.bound = core.vertexBound() * (1 + 1e-12);
  const auto& fs = core.faces();
  out.normals.resize(fs.size());
  out.offsets.resize(fs.size());
  for (size_t i = 0; i < fs.size(); ++i) {
    out.normals[i] = R * fs[i].normal;
    out.offsets[i] = fs[i].offset + out.normals[i].dot(x);
  }
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Closest point on segment [a, b] to p; t in [0, 1].
inline double segmentClosest(const Vec3& a, const Vec3& b, const Vec3& p, Vec3& q) {
  const Vec3 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  q = a + t * d;
  return t;
}

// Whether pp, a point on face f's plane, lies inside the face polygon (edges included): the
// test of closestMasked's face loop.
bool insideFace(const PosedPolyhedron& P, int f, const Vec3& pp) {
  const Vec3& n = P.normals[f];
  const auto& fv = P.core->faces()[f].verts;
  const int m = static_cast<int>(fv.size());
  for (int k = 0; k < m; ++k) {
    const Vec3& a = P.verts[fv[k]];
    const Vec3& b = P.verts[fv[(k + 1) % m]];
    if ((b - a).cross(pp - a).dot(n) < 0) return false;
  }
  return true;
}

// Closest point of p on core P using only faces in `mask` (bit f set) for the polygon
// tests; `mask` = all ones uses every face. A point farther than `cutoff` (m) from the core
// may return early with a distance > cutoff and no closest point. `deepest_first`: try the
// deepest face before the loop (the fast manifold; the first implementation did not). The first
// pass over the faces finds the deepest one (p inside) and keeps every signed distance for the
// second.
double closestMasked(const PosedPolyhedron& P, const Vec3& p, uint64_t mask, Vec3& q, int& kind,
                     int& index, double cutoff, bool deepest_first) {
  // Beyond the ball that holds the core by more than `cutoff`: so is the core (no face loop).
  const double reach = P.bound + cutoff;
  const double c2 = (p - P.centre).squaredNorm();
  if (c2 > reach * reach) {
    kind = 0;
    index = 0;
    return std::sqrt(c2) - P.bound;
  }
  thread_local std::vector<double> sdv;
  const ConvexPolyhedron& core = *P.core;
  const int nf = static_cast<int>(P.normals.size());
  if (sdv.size() < static_cast<size_t>(nf)) sdv.resize(nf);
  double maxsd = -kInf;
  int maxf = 0;
  for (int f = 0; f < nf; ++f) {
    const double sd = P.normals[f].dot(p) - P.offsets[f];
    // A face plane more than `cutoff` away: so is the core (it lies behind every face).
    if (sd > cutoff && !P.thin) {
      kind = 0;
      index = f;
      return sd;
    }
    sdv[f] = sd;
    if (sd > maxsd) maxsd = sd, maxf = f;
  }
  if (maxsd <= 0 && !P.thin) {
    q = p - maxsd * P.normals[maxf];
    kind = 0;
    index = maxf;
    return maxsd;
  }
  // Outside: if p projects into a face, that face is the deepest one (its distance is the
  // core's, which no face plane exceeds), so try it first; else the closest edge or vertex.
  if (deepest_first && !P.thin && (maxf >= 64 || ((mask >> maxf) & 1)) &&
      insideFace(P, maxf, p - maxsd * P.normals[maxf])) {
    q = p - maxsd * P.normals[maxf];
    kind = 0;
    index = maxf;
    return maxsd;
  }
  double best2 = kInf;
  for (int f = 0; f < nf; ++f) {
    if (f < 64 && !((mask >> f) & 1)) continue;
    const double sd = sdv[f];
    if (sd < 0) continue;
    const Vec3& n = P.normals[f];
    const Vec3 pp = p - sd * n;
    const auto& fv = core.faces()[f].verts;
    const int m = static_cast<int>(fv.size());
    bool inside = true;
    for (int k = 0; k < m; ++k) {
      const Vec3& a = P.verts[fv[k]];
      const Vec3& b = P.verts[fv[(k + 1) % m]];
      if ((b - a).cross(pp - a).dot(n) < 0) {
        inside = false;
        Vec3 c;
        const double t = segmentClosest(a, b, p, c);
        const double d2 = (p - c).squaredNorm();
        if (d2 < best2) {
          best2 = d2;
          q = c;
          if (t <= 0) {
            kind = 2, index = fv[k];
          } else if (t >= 1) {
            kind = 2, index = fv[(k + 1) % m];
          } else {
            kind = 1, index = core.faceEdges(f)[k];
          }
        }
      }
    }
    if (inside) {
      q = pp;
      kind = 0;
      index = f;
      return sd;
    }
  }
  return std::sqrt(best2);
}

inline void emit(std::vector<ContactPoint>& out, const Vec3& pa, const Vec3& pb, double d,
                 double ra, double rb, uint32_t key) {
  // pa on core A, pb on core B, d = |pb - pa| > 0.
  const Vec3 n = (pb - pa) / d;
  const double depth = ra + rb - d;
  out.push_back({pa + n * (ra - 0.5 * depth), n, depth, key});
}

}  // namespace

double closestOnCore(const PosedPolyhedron& P, const Vec3& p, Vec3& q, int& kind, int& index) {
  return closestMasked(P, p, ~uint64_t(0), q, kind, index, kInf, false);
}

double segmentGap(const Vec3& p1, const Vec3& d1, double a, const Vec3& p2, const Vec3& d2,
                  double e) {
  const Vec3 r = p1 - p2;
  const double b = d1.dot(d2), c = d1.dot(r), f = d2.dot(r);
  const double denom = a * e - b * b;
  double s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  const Vec3 v = (p2 + t * d2) - (p1 + s * d1);
  const double len = v.norm();
  if (!(len > 0)) return 0;
  const Vec3 u = v / len;
  const double u1 = u.dot(p1), u2 = u.dot(p2);
  return std::min(u2, u2 + u.dot(d2)) - std::max(u1, u1 + u.dot(d1));
}

namespace {

// A lower bound (m) on the distance from p to core P: its distance beyond the ball that holds
// the core, or beyond the farthest face plane (the core lies behind every face plane).
double coreGapBound(const PosedPolyhedron& P, const Vec3& p) {
  double lb = (p - P.centre).norm() - P.bound;
  for (size_t f = 0; f < P.normals.size(); ++f)
    lb = std::max(lb, P.normals[f].dot(p) - P.offsets[f]);
  return lb;
}

// Per-thread scratch of the fast manifold: sized once, reused by every pair.
struct PairScratch {
  std::vector<double> projA, projB;  // vertex . n
  std::vector<char> candA, candB;    // inside the slab (of the edge search)
  std::vector<int> listA, listB;     // the vertices inside the slab
  std::vector<int> vvPartner;        // A vertex -> B vertex of a vertex-vertex contact
  struct Edge {
    int index;
    Vec3 p, d;          // start (m), direction (end - start)
    double len2;        // |d|^2
    Vec3 lo, hi;        // bounding box (m)
    double pmin, pmax;  // interval along n (m)
  };
  std::vector<Edge> edgesA, edgesB;
};

// The faces of P with a vertex among the `count` candidates in `list`, as bits (all ones for
// cores of more than 64 faces: every face then takes the polygon test).
uint64_t candidateFaces(const PosedPolyhedron& P, const int* list, int count) {
  const auto& bits = P.core->vertexFaceBits();
  if (bits.empty()) return ~uint64_t(0);
  uint64_t m = 0;
  for (int k = 0; k < count; ++k) m |= bits[list[k]];
  return m;
}

// The indices of the vertices whose flag in `cand` is set, in order; their count.
int candidateList(const std::vector<char>& cand, std::vector<int>& list) {
  list.resize(cand.size());
  int n = 0;
  for (int i = 0; i < static_cast<int>(cand.size()); ++i) {
    list[n] = i;
    n += cand[i] != 0;
  }
  return n;
}

// The edges of P with an end in the slab, with their boxes and intervals along n.
void candidateEdges(const PosedPolyhedron& P, const std::vector<char>& cand,
                    const std::vector<double>& proj, std::vector<PairScratch::Edge>& out) {
  out.clear();
  const auto& edges = P.core->edges();
  for (int i = 0; i < static_cast<int>(edges.size()); ++i) {
    const PolyEdge& e = edges[i];
    if (!cand[e.a] && !cand[e.b]) continue;
    const Vec3& p = P.verts[e.a];
    const Vec3& q = P.verts[e.b];
    const Vec3 d = q - p;
    out.push_back({i, p, d, d.squaredNorm(), p.cwiseMin(q), p.cwiseMax(q),
                   std::min(proj[e.a], proj[e.b]), std::max(proj[e.a], proj[e.b])});
  }
}

// The edge-edge contact of edges i of A (from p1 along d1, a = |d1|^2) and j of B: where the
// closest points of the two lines are interior to both and closer than R.
[[gnu::always_inline]] inline void edgeEdge(const PosedPolyhedron& A, const PosedPolyhedron& B,
                                            double R, int i, const Vec3& p1, const Vec3& d1,
                                            double a, int j, const Vec3& p2, const Vec3& d2,
                                            double e, std::vector<ContactPoint>& out) {
  const double b = d1.dot(d2);
  const double denom = a * e - b * b;
  if (denom <= 1e-12 * a * e) return;  // parallel: covered by the vertex tests
  const Vec3 r = p1 - p2;
  const double c = d1.dot(r), f = d2.dot(r);
  // s = sn / denom and t = tn / denom with denom > 0: numerators outside (0, denom] give
  // quotients outside (0, 1) (rounding is monotone), so those pairs skip the divisions.
  const double sn = b * f - c * e, tn = a * f - b * c;
  if (!(sn > 0 && sn <= denom && tn > 0 && tn <= denom)) return;
  const double s = sn / denom;
  const double t = tn / denom;
  if (!(s > 0 && s < 1 && t > 0 && t < 1)) return;
  const Vec3 c1 = p1 + s * d1, c2 = p2 + t * d2;
  const double dist = (c2 - c1).norm();
  if (dist >= R || dist <= 1e-15) return;
  emit(out, c1, c2, dist, A.radius, B.radius, featureKey(FeatureKind::EdgeEdge, i, j));
}

// The vertex contacts: each candidate vertex of A (the nA indices in listA, ascending)
// against core B, then of B against core A (a vertex-vertex contact counted once, from A).
// `cutoff` and `deepest_first` as for closestMasked; vvPartner is scratch of A's vertex count.
void vertexContacts(const PosedPolyhedron& A, const PosedPolyhedron& B, const int* listA, int nA,
                    const int* listB, int nB, uint64_t maskA, uint64_t maskB, double R,
                    double cutoff, bool deepest_first, std::vector<int>& vvPartner,
                    std::vector<ContactPoint>& out) {
  vvPartner.assign(A.verts.size(), -1);
  for (int k = 0; k < nA; ++k) {
    const int i = listA[k];
    Vec3 q;
    int kind = 0, idx = 0;
    const double d = closestMasked(B, A.verts[i], maskB, q, kind, idx, cutoff, deepest_first);
    if (d >= R) continue;
    if (d <= 1e-15) {  // vertex inside core B: depth from the nearest face
      const Vec3 nn = -B.normals[idx];
      const double depth = A.radius + B.radius - d;
      out.push_back({A.verts[i] + nn * (A.radius - 0.5 * depth), nn, depth,
                     featureKey(FeatureKind::VertexA, i, 0)});
      continue;
    }
    if (kind == 2) vvPartner[i] = idx;
    emit(out, A.verts[i], q, d, A.radius, B.radius, featureKey(FeatureKind::VertexA, i, 0));
  }
  for (int k = 0; k < nB; ++k) {
    const int j = listB[k];
    Vec3 q;
    int kind = 0, idx = 0;
    const double d = closestMasked(A, B.verts[j], maskA, q, kind, idx, cutoff, deepest_first);
    if (d >= R) continue;
    if (kind == 2 && vvPartner[idx] == j) continue;  // vertex-vertex, already counted from A
    if (d <= 1e-15) {
      const Vec3 nn = A.normals[idx];
      const double depth = A.radius + B.radius - d;
      out.push_back({B.verts[j] - nn * (B.radius - 0.5 * depth), nn, depth,
                     featureKey(FeatureKind::VertexB, j, 0)});
      continue;
    }
    emit(out, q, B.verts[j], d, A.radius, B.radius, featureKey(FeatureKind::VertexB, j, 0));
  }
}

}  // namespace

int roundedPairContacts(const PosedPolyhedron& A, const PosedPolyhedron& B, const Vec3& n_hint,
                        double extra, std::vector<ContactPoint>& out, double* gap,
                        const EdgeList* reuse, EdgeShortlist* fresh) {
  thread_local PairScratch S;
  const size_t start = out.size();
  if (fresh) fresh->valid_for = -1;  // no shortlist unless the edge search runs
  // Shortlists pack two edge indices in 16 bits each: none for cores with more edges.
  if (A.core->edges().size() > 0xFFFF || B.core->edges().size() > 0xFFFF) fresh = nullptr;
  const double R = A.radius + B.radius + extra;
  const Vec3 n = n_hint.normalized();
  const int nva = static_cast<int>(A.verts.size()), nvb = static_cast<int>(B.verts.size());
  S.projA.resize(nva);
  S.projB.resize(nvb);
  double hA = -kInf, hB = kInf;
  for (int i = 0; i < nva; ++i) hA = std::max(hA, S.projA[i] = A.verts[i].dot(n));
  for (int j = 0; j < nvb; ++j) hB = std::min(hB, S.projB[j] = B.verts[j].dot(n));
  if (gap) *gap = 0;
  // Separated along n by more than R: no vertex of either core lies in the slab.
  if (hB - hA > R) {
    if (gap) *gap = (hB - hA) - R;
    return 0;
  }
  const double loA = hB - R, hiB = hA + R;
  // The vertices in the slab, as ascending index lists (branch-free).
  S.listA.resize(nva);
  S.listB.resize(nvb);
  int nA = 0, nB = 0;
  for (int i = 0; i < nva; ++i) {
    S.listA[nA] = i;
    nA += S.projA[i] >= loA;
  }
  for (int j = 0; j < nvb; ++j) {
    S.listB[nB] = j;
    nB += S.projB[j] <= hiB;
  }
  // The faces for the polygon tests come from the whole slab, shortlist or not (the same
  // arithmetic either way).
  const uint64_t maskA = candidateFaces(A, S.listA.data(), nA);
  const uint64_t maskB = candidateFaces(B, S.listB.data(), nB);
  // Rejections beyond R are conservative by a margin of 1e-9 R (rounding).
  const double Rm = R * (1 + 1e-9);

  if (reuse) {
    // A shortlist: a header (A's vertex count << 16 | B's), the vertices that could come
    // within R (ascending), then the edge pairs. Its vertices in this step's slab are the
    // slab's vertices but for ones too far from the other core to touch.
    const uint32_t* v = reuse->pairs + 1;
    const int lA = static_cast<int>(reuse->pairs[0] >> 16), lB = reuse->pairs[0] & 0xFFFF;
    int mA = 0, mB = 0;
    for (int k = 0; k < lA; ++k) {
      S.listA[mA] = static_cast<int>(v[k]);
      mA += S.projA[v[k]] >= loA;
    }
    v += lA;
    for (int k = 0; k < lB; ++k) {
      S.listB[mB] = static_cast<int>(v[k]);
      mB += S.projB[v[k]] <= hiB;
    }
    nA = mA, nB = mB;
  }
  vertexContacts(A, B, S.listA.data(), nA, S.listB.data(), nB, maskA, maskB, R, Rm, true,
                 S.vvPartner, out);
  // Edge-edge pairs with interior closest points.
  if (reuse) {
    // An edge in contact has an end in the slab (its closest point lies within R of core B
    // along n, so above loA; B's likewise): pairs with an edge wholly outside the slab, by
    // more than 1e-9 R to spare for rounding, are skipped.
    // The list runs by A's edge, then B's: A's edge is looked at once for its run of pairs.
    const double loAm = loA - 1e-9 * R, hiBm = hiB + 1e-9 * R;
    int last = -1;
    bool outsideA = false;
    Vec3 p1 = Vec3::Zero(), d1 = Vec3::Zero();
    double a1 = 0;
    const int first = 1 + static_cast<int>(reuse->pairs[0] >> 16) + (reuse->pairs[0] & 0xFFFF);
    for (int k = first; k < reuse->count; ++k) {
      const int i = static_cast<int>(reuse->pairs[k] >> 16), j = reuse->pairs[k] & 0xFFFF;
      if (i != last) {
        last = i;
        const PolyEdge& ea = A.core->edges()[i];
        outsideA = std::max(S.projA[ea.a], S.projA[ea.b]) < loAm;
        p1 = A.verts[ea.a];
        d1 = A.verts[ea.b] - p1;
        a1 = d1.squaredNorm();
      }
      if (outsideA) continue;
      const PolyEdge& eb = B.core->edges()[j];
      if (std::min(S.projB[eb.a], S.projB[eb.b]) > hiBm) continue;
      const Vec3 d2 = B.verts[eb.b] - B.verts[eb.a];
      edgeEdge(A, B, R, i, p1, d1, a1, j, B.verts[eb.a], d2, d2.squaredNorm(), out);
    }
    return static_cast<int>(out.size() - start);
  }
  // The search: edges with an end in the slab (wider by the shortlist's margin when one is
  // made). Two edges whose boxes, or whose intervals along n, are more than R apart cannot
  // be that close (a margin of 1e-9 R keeps the rejection conservative under rounding); the
  // rest get the closest-point test.
  const double L = fresh ? kShortlistMargin : 0.0;
  const double RL = Rm + L;
  S.candA.resize(nva);
  S.candB.resize(nvb);
  if (fresh) {
    fresh->pairs.clear();
    double g = kInf;  // the nearest excluded vertex, beyond R
    for (int i = 0; i < nva; ++i) {
      S.candA[i] = S.projA[i] >= loA - L;
      if (!S.candA[i]) g = std::min(g, loA - S.projA[i]);
    }
    for (int j = 0; j < nvb; ++j) {
      S.candB[j] = S.projB[j] <= hiB + L;
      if (!S.candB[j]) g = std::min(g, S.projB[j] - hiB);
    }
    // The vertices of the wider slab that could come within R of the other core before the
    // list runs out; one farther than R + L by a lower bound on its distance is left out, and
    // bounds the list's validity like the vertices outside the slab. (A thin core's two faces
    // bound it too: it lies in their common plane.)
    fresh->pairs.push_back(0);
    uint32_t counts[2] = {0, 0};
    for (int side = 0; side < 2; ++side) {
      const PosedPolyhedron& P = side == 0 ? A : B;
      const PosedPolyhedron& Q = side == 0 ? B : A;
      const std::vector<char>& cand = side == 0 ? S.candA : S.candB;
      for (int i = 0; i < static_cast<int>(P.verts.size()); ++i) {
        if (!cand[i]) continue;
        const double lb = coreGapBound(Q, P.verts[i]);
        if (lb > RL) {
          g = std::min(g, lb - Rm);
          continue;
        }
        fresh->pairs.push_back(static_cast<uint32_t>(i));
        ++counts[side];
      }
    }
    fresh->pairs[0] = counts[0] << 16 | counts[1];
    fresh->valid_for = g;
  } else {
    for (int i = 0; i < nva; ++i) S.candA[i] = S.projA[i] >= loA;
    for (int j = 0; j < nvb; ++j) S.candB[j] = S.projB[j] <= hiB;
  }
  candidateEdges(A, S.candA, S.projA, S.edgesA);
  candidateEdges(B, S.candB, S.projB, S.edgesB);
  for (const PairScratch::Edge& E1 : S.edgesA) {
    for (const PairScratch::Edge& E2 : S.edgesB) {
      // One branch for the seven tests (| not ||: most pairs pass them all).
      if ((E2.pmin - E1.pmax > RL) | (E1.lo.x() - E2.hi.x() > RL) | (E2.lo.x() - E1.hi.x() > RL) |
          (E1.lo.y() - E2.hi.y() > RL) | (E2.lo.y() - E1.hi.y() > RL) |
          (E1.lo.z() - E2.hi.z() > RL) | (E2.lo.z() - E1.hi.z() > RL)) {
        if (fresh) {
          const double sep =
              std::max({E2.pmin - E1.pmax, E1.lo.x() - E2.hi.x(), E2.lo.x() - E1.hi.x(),
                        E1.lo.y() - E2.hi.y(), E2.lo.y() - E1.hi.y(), E1.lo.z() - E2.hi.z(),
                        E2.lo.z() - E1.hi.z()});
          fresh->valid_for = std::min(fresh->valid_for, sep - Rm);
        }
        continue;
      }
      if (fresh) {
        // A pair whose segments lie more than R + L apart cannot touch, and stays out of the
        // shortlist (the reuse loop's cost is its length) until the bodies have moved that
        // far; it needs no closest-point test either.
        const double sep = segmentGap(E1.p, E1.d, E1.len2, E2.p, E2.d, E2.len2);
        if (sep > RL) {
          fresh->valid_for = std::min(fresh->valid_for, sep - Rm);
          continue;
        }
        fresh->pairs.push_back(static_cast<uint32_t>(E1.index) << 16 | E2.index);
      }
      edgeEdge(A, B, R, E1.index, E1.p, E1.d, E1.len2, E2.index, E2.p, E2.d, E2.len2, out);
    }
  }
  return static_cast<int>(out.size() - start);
}

int roundedPairContactsReference(const PosedPolyhedron& A, const PosedPolyhedron& B,
                                 const Vec3& n_hint, double extra, std::vector<ContactPoint>& out,
                                 bool slab) {
  const size_t start = out.size();
  const double R = A.radius + B.radius + extra;
  const Vec3 n = n_hint.normalized();
  double hA = -kInf, hB = kInf;
  for (const Vec3& v : A.verts) hA = std::max(hA, v.dot(n));
  for (const Vec3& v : B.verts) hB = std::min(hB, v.dot(n));
  const double loA = hB - R, hiB = hA + R;
  const int nva = static_cast<int>(A.verts.size()), nvb = static_cast<int>(B.verts.size());
  // Candidate vertices.
  std::vector<char> candA(nva), candB(nvb);
  for (int i = 0; i < nva; ++i) candA[i] = !slab || A.verts[i].dot(n) >= loA;
  for (int i = 0; i < nvb; ++i) candB[i] = !slab || B.verts[i].dot(n) <= hiB;
  std::vector<int> listA, listB;
  const int nA = candidateList(candA, listA), nB = candidateList(candB, listB);
  const uint64_t maskA = candidateFaces(A, listA.data(), nA);
  const uint64_t maskB = candidateFaces(B, listB.data(), nB);

  std::vector<int> vvPartner;
  vertexContacts(A, B, listA.data(), nA, listB.data(), nB, maskA, maskB, R, kInf, false, vvPartner,
                 out);
  // Edge-edge pairs with interior closest points.
  const auto& ea = A.core->edges();
  const auto& eb = B.core->edges();
  for (int i = 0; i < static_cast<int>(ea.size()); ++i) {
    if (!candA[ea[i].a] && !candA[ea[i].b]) continue;
    const Vec3& p1 = A.verts[ea[i].a];
    const Vec3 d1 = A.verts[ea[i].b] - p1;
    const double a = d1.squaredNorm();
    for (int j = 0; j < static_cast<int>(eb.size()); ++j) {
      if (!candB[eb[j].a] && !candB[eb[j].b]) continue;
      const Vec3& p2 = B.verts[eb[j].a];
      const Vec3 d2 = B.verts[eb[j].b] - p2;
      edgeEdge(A, B, R, i, p1, d1, a, j, p2, d2, d2.squaredNorm(), out);
    }
  }
  return static_cast<int>(out.size() - start);
}

int planeContacts(const PosedPolyhedron& A, const Vec3& m, double c, double extra,
                  std::vector<ContactPoint>& out) {
  // Wall solid: {x : m . x <= c}; m is the wall's outward normal (towards the particle).
  int count = 0;
  for (int i = 0; i < static_cast<int>(A.verts.size()); ++i) {
    const double h = m.dot(A.verts[i]) - c;
    const double depth = A.radius - h;
    if (depth <= -extra) continue;
    out.push_back({A.verts[i] - m * (A.radius - 0.5 * depth), -m, depth,
                   featureKey(FeatureKind::VertexA, i, 0)});
    ++count;
  }
  return count;
}

namespace {

// Separation of B from A along axis n (pointing from A to B): min_B - max_A.
inline double axisSeparation(const PosedPolyhedron& A, const PosedPolyhedron& B, const Vec3& n) {
  double maxA = -kInf, minB = kInf;
  for (const Vec3& v : A.verts) maxA = std::max(maxA, v.dot(n));
  for (const Vec3& v : B.verts) minB = std::min(minB, v.dot(n));
  return minB - maxA;
}

Vec3 centroid(const std::vector<Vec3>& vs) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : vs) c += v;
  return c / static_cast<double>(vs.size());
}

// Clips polygon `poly` against the half-space n . x <= d.
void clipPolygon(std::vector<Vec3>& poly, const Vec3& n, double d) {
  std::vector<Vec3> out;
  const size_t m = poly.size();
  for (size_t k = 0; k < m; ++k) {
    const Vec3& a = poly[k];
    const Vec3& b = poly[(k + 1) % m];
    const double da = n.dot(a) - d, db = n.dot(b) - d;
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  poly.swap(out);
}

}  // namespace

int sharpPairContacts(const PosedPolyhedron& A, const PosedPolyhedron& B,
                      std::vector<ContactPoint>& out) {
  const Vec3 cA = centroid(A.verts), cB = centroid(B.verts);
  // Face axes of A (normal from A to B), of B (minus its normal), then edge-edge axes.
  double best = -kInf;
  int bestType = -1, bestIdx = -1, bestEa = -1, bestEb = -1;
  Vec3 bestN = Vec3::Zero();
  for (int f = 0; f < static_cast<int>(A.normals.size()); ++f) {
    const double s = axisSeparation(A, B, A.normals[f]);
    if (s > 0) return 0;
    if (s > best) best = s, bestType = 0, bestIdx = f, bestN = A.normals[f];
  }
  for (int f = 0; f < static_cast<int>(B.normals.size()); ++f) {
    const double s = axisSeparation(A, B, -B.normals[f]);
    if (s > 0) return 0;
    if (s > best + 1e-12) best = s, bestType = 1, bestIdx = f, bestN = -B.normals[f];
  }
  const double faceBest = best;
  const auto& ea = A.core->edges();
  const auto& eb = B.core->edges();
  for (int i = 0; i < static_cast<int>(ea.size()); ++i) {
    const Vec3 da = A.verts[ea[i].b] - A.verts[ea[i].a];
    for (int j = 0; j < static_cast<int>(eb.size()); ++j) {
      const Vec3 db = B.verts[eb[j].b] - B.verts[eb[j].a];
      Vec3 n = da.cross(db);
      const double len = n.norm();
      if (len < 1e-9 * da.norm() * db.norm()) continue;
      n /= len;
      if (n.dot(cB - cA) < 0) n = -n;
      const double s = axisSeparation(A, B, n);
      if (s > 0) return 0;
      // Prefer a face axis unless an edge axis is clearly better (stable patches).
      if (s > best && s > faceBest + 1e-9 * (1 + std::abs(faceBest)))
        best = s, bestType = 2, bestEa = i, bestEb = j, bestN = n;
    }
  }
  const size_t start = out.size();
  if (bestType == 2) {
    const Vec3& p1 = A.verts[ea[bestEa].a];
    const Vec3 d1 = A.verts[ea[bestEa].b] - p1;
    const Vec3& p2 = B.verts[eb[bestEb].a];
    const Vec3 d2 = B.verts[eb[bestEb].b] - p2;
    const double a = d1.squaredNorm(), e = d2.squaredNorm(), b = d1.dot(d2);
    const Vec3 r = p1 - p2;
    const double c = d1.dot(r), f = d2.dot(r);
    const double denom = a * e - b * b;
    const double s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
    const double t = std::clamp((a * f - b * c) / denom, 0.0, 1.0);
    const Vec3 c1 = p1 + s * d1, c2 = p2 + t * d2;
    out.push_back(
        {0.5 * (c1 + c2), bestN, -best, featureKey(FeatureKind::EdgeEdge, bestEa, bestEb)});
    return 1;
  }
  // Reference face on A (type 0) or B (type 1); incident face: the other body's face most
  // anti-parallel to the reference normal.
  const PosedPolyhedron& Ref = bestType == 0 ? A : B;
  const PosedPolyhedron& Inc = bestType == 0 ? B : A;
  const Vec3 nref = Ref.normals[bestIdx];
  int inc = 0;
  double most = kInf;
  for (int f = 0; f < static_cast<int>(Inc.normals.size()); ++f) {
    const double d = Inc.normals[f].dot(nref);
    if (d < most) most = d, inc = f;
  }
  std::vector<Vec3> poly;
  for (int v : Inc.core->faces()[inc].verts) poly.push_back(Inc.verts[v]);
  const auto& rv = Ref.core->faces()[bestIdx].verts;
  const int m = static_cast<int>(rv.size());
  for (int k = 0; k < m && !poly.empty(); ++k) {
    const Vec3& a = Ref.verts[rv[k]];
    const Vec3& b = Ref.verts[rv[(k + 1) % m]];
    const Vec3 side = (b - a).cross(nref).normalized();  // outward side-plane normal
    clipPolygon(poly, side, side.dot(a));
  }
  const double dref = Ref.offsets[bestIdx];
  int k = 0;
  for (const Vec3& p : poly) {
    const double depth = dref - nref.dot(p);
    if (depth <= 0) continue;
    // Point halfway between the incident point and its projection on the reference face.
    const Vec3 mid = p + nref * (0.5 * depth);
    out.push_back({mid, bestN, depth, featureKey(FeatureKind::Single, bestIdx, k++)});
  }
  return static_cast<int>(out.size() - start);
}

}  // namespace facet
