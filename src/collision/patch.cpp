#include "collision/patch.h"

#include <algorithm>
#include <cmath>

namespace facet {
namespace {

struct P2 {
  double s, t;
};

// Keeps the part of `poly` where a s + b t + c <= 0; `out` is scratch (its capacity is kept,
// so clipping allocates nothing once the buffers have grown).
void clipHalfPlane(std::vector<P2>& poly, std::vector<P2>& out, double a, double b, double c) {
  out.clear();
  const size_t m = poly.size();
  for (size_t k = 0; k < m; ++k) {
    const P2& p = poly[k];
    const P2& q = poly[(k + 1) % m];
    const double fp = a * p.s + b * p.t + c, fq = a * q.s + b * q.t + c;
    if (fp <= 0) out.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
      const double u = fp / (fp - fq);
      out.push_back({p.s + u * (q.s - p.s), p.t + u * (q.t - p.t)});
    }
  }
  poly.swap(out);
}

int bestFace(const PosedPolyhedron& P, const Vec3& dir) {
  int best = 0;
  double bd = -2;
  for (int f = 0; f < static_cast<int>(P.normals.size()); ++f) {
    const double d = P.normals[f].dot(dir);
    if (d > bd) bd = d, best = f;
  }
  return best;
}

}  // namespace

bool facePatch(const PosedPolyhedron& A, const PosedPolyhedron* B, const Vec3& plane_m,
               double plane_c, const Vec3& n, double tilt_full, double tilt_off, Patch& out) {
  const int fa = bestFace(A, n);
  const Vec3 nA = A.normals[fa];
  const double dA = A.offsets[fa];
  int fb = -1;
  Vec3 nB = plane_m;
  double dB = plane_c;
  if (B) {
    fb = bestFace(*B, -n);
    nB = B->normals[fb];
    dB = B->offsets[fb];
  }
  const double cosT = std::clamp(-nA.dot(nB), -1.0, 1.0);
  const double tilt = std::acos(cosT);
  if (tilt >= tilt_off) return false;
  double w = 1;
  if (tilt > tilt_full) {
    const double x = (tilt_off - tilt) / (tilt_off - tilt_full);
    w = x * x * (3 - 2 * x);
  }
  const Vec3 u = (nA - nB).normalized();
  const Vec3 e1 = u.unitOrthogonal();
  const Vec3 e2 = u.cross(e1);
  const auto& facesA = A.core->faces()[fa].verts;
  Vec3 o = Vec3::Zero();
  for (int v : facesA) o += A.verts[v];
  o /= static_cast<double>(facesA.size());
  // Per-thread polygon buffers: the contact laws call this for every face-face pair.
  thread_local std::vector<P2> poly, scratch;
  poly.clear();
  for (int v : facesA) {
    const Vec3 d = A.verts[v] - o;
    poly.push_back({d.dot(e1), d.dot(e2)});
  }
  if (B) {
    // B's face runs counter-clockwise about nB ~ -u, so clockwise in the (e1, e2) frame.
    const auto& fv = B->core->faces()[fb].verts;
    const int m = static_cast<int>(fv.size());
    for (int k = 0; k < m && !poly.empty(); ++k) {
      const Vec3 p = B->verts[fv[k]] - o, q = B->verts[fv[(k + 1) % m]] - o;
      const double ps = p.dot(e1), pt = p.dot(e2), qs = q.dot(e1), qt = q.dot(e2);
      // Going p -> q clockwise, the inside is to the right: keep cross((q-p),(x-p)) <= 0.
      const double a = -(qt - pt), b = (qs - ps);
      clipHalfPlane(poly, scratch, a, b, -(a * ps + b * pt));
    }
  }
  if (poly.size() < 3) return false;
  // Gap along u between the two face planes at (s, t): linear; depth = R - gap.
  const double R = A.radius + (B ? B->radius : 0.0);
  const double nau = nA.dot(u), nbu = nB.dot(u);
  auto lamA = [&](double s, double t) { return (dA - nA.dot(o + s * e1 + t * e2)) / nau; };
  auto lamB = [&](double s, double t) { return (dB - nB.dot(o + s * e1 + t * e2)) / nbu; };
  // depth(s, t) = g0 + gs s + gt t.
  const double g0 = R - (lamB(0, 0) - lamA(0, 0));
  const double gs = -(lamB(1, 0) - lamA(1, 0)) - (g0 - R);
  const double gt = -(lamB(0, 1) - lamA(0, 1)) - (g0 - R);
  auto depth = [&](const P2& p) { return g0 + gs * p.s + gt * p.t; };
  clipHalfPlane(poly, scratch, -gs, -gt, -g0);  // keep depth >= 0
  if (poly.size() < 3) return false;
  double area = 0, I0 = 0, Is = 0, It = 0;
  const P2& p0 = poly[0];
  for (size_t k = 1; k + 1 < poly.size(); ++k) {
    const P2& p1 = poly[k];
    const P2& p2 = poly[k + 1];
    const double at = 0.5 * ((p1.s - p0.s) * (p2.t - p0.t) - (p2.s - p0.s) * (p1.t - p0.t));
    const double d0 = depth(p0), d1 = depth(p1), d2 = depth(p2);
    const double sd = d0 + d1 + d2;
    area += at;
    I0 += at * sd / 3;
    Is += at / 12 * (p0.s * d0 + p1.s * d1 + p2.s * d2 + (p0.s + p1.s + p2.s) * sd);
    It += at / 12 * (p0.t * d0 + p1.t * d1 + p2.t * d2 + (p0.t + p1.t + p2.t) * sd);
  }
  if (!(area > 0) || !(I0 > 0)) return false;
  const double cs = Is / I0, ct = It / I0;
  out.weight = w;
  out.normal = u;
  out.center = o + cs * e1 + ct * e2 + u * (0.5 * (lamA(cs, ct) + lamB(cs, ct)));
  out.mean_depth = I0 / area;
  out.area = area;
  const size_t na = facesA.size();
  out.corners = static_cast<double>(B ? std::min(na, B->core->faces()[fb].verts.size()) : na);
  return true;
}

}  // namespace facet
