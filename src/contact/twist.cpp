#include "contact/twist.h"

#include <algorithm>
#include <cmath>

#include "contact/laws.h"

namespace facet {
namespace {

struct P2 {
  double x, y;
};
double cross(const P2& o, const P2& a, const P2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Andrew's monotone chain: the hull counter-clockwise, collinear points dropped.
int convexHull(P2* p, int n, P2* hull) {
  std::sort(p, p + n,
            [](const P2& a, const P2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  return std::max(1, k - 1);
}

// (1/6) (s h sqrt(h^2 + s^2) + h^3 asinh(s / h)): the integral of r dA over the triangle from
// the origin to the points of a line at distance h > 0, from its foot to signed position s.
double fanIntegral(double s, double h) {
  return (s * h * std::sqrt(h * h + s * s) + h * h * h * std::asinh(s / h)) / 6;
}

// A uniform segment from a to b (2D, about the origin).
PatchMoments segmentMoments(const P2& a, const P2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
  PatchMoments m;
  if (len <= 0) {
    m.mean_r2 = a.x * a.x + a.y * a.y;
    m.mean_r = std::sqrt(m.mean_r2);
    return m;
  }
  const double tx = dx / len, ty = dy / len;
  const double s1 = a.x * tx + a.y * ty, s2 = s1 + len;  // positions along the line from its foot
  const double h = std::abs(a.x * ty - a.y * tx);        // the origin's distance from the line
  auto G = [h](double s) {                               // the integral of sqrt(h^2 + s^2) ds
    return h > 0 ? 0.5 * (s * std::sqrt(h * h + s * s) + h * h * std::asinh(s / h))
                 : 0.5 * s * std::abs(s);
  };
  m.mean_r = (G(s2) - G(s1)) / len;
  m.mean_r2 = h * h + (s2 * s2 * s2 - s1 * s1 * s1) / (3 * len);
  return m;
}

}  // namespace

PatchMoments patchMoments(const ContactPoint* pts, int n, const Vec3& center, const Vec3& normal) {
  if (n < 2) return {};
  const Vec3 u = normal.unitOrthogonal(), v = normal.cross(u);
  constexpr int kMax = 64;
  P2 p[kMax], hull[2 * kMax];  // the monotone chain holds at most 2 n points at once
  n = std::min(n, kMax);
  double extent2 = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 d = pts[k].point - center;
    p[k] = {d.dot(u), d.dot(v)};
    extent2 = std::max(extent2, p[k].x * p[k].x + p[k].y * p[k].y);
  }
  const int h = n >= 3 ? convexHull(p, n, hull) : 0;
  double area = 0;
  for (int k = 0; k < h; ++k) area += 0.5 * (hull[k].x * hull[k + 1].y - hull[k].y * hull[k + 1].x);
  // Collinear within rounding (an area below 1e-9 of the extent squared): a segment, from the
  // two points farthest apart.
  if (h < 3 || area <= 1e-9 * extent2) {
    int i0 = 0, i1 = 1;
    double far = -1;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double d = std::hypot(p[i].x - p[j].x, p[i].y - p[j].y);
        if (d > far) far = d, i0 = i, i1 = j;
      }
    return segmentMoments(p[i0], p[i1]);
  }
  // A fan of triangles from the centre: the integrals of r and r^2 over each, signed by its
  // orientation (the centre may lie outside the polygon).
  double int_r = 0, int_r2 = 0;
  for (int k = 0; k < h; ++k) {
    const P2 &a = hull[k], &b = hull[k + 1];
    const double c = a.x * b.y - a.y * b.x;  // twice the signed area
    int_r2 += c / 12 * (a.x * a.x + a.y * a.y + b.x * b.x + b.y * b.y + a.x * b.x + a.y * b.y);
    const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
    if (len <= 0) continue;
    const double tx = dx / len, ty = dy / len;
    const double dist = std::abs(a.x * ty - a.y * tx);
    if (dist <= 1e-12 * len) continue;  // the centre on this edge's line: no area
    const double s1 = a.x * tx + a.y * ty, s2 = s1 + len;
    const double part = std::abs(fanIntegral(s2, dist) - fanIntegral(s1, dist));
    int_r += c >= 0 ? part : -part;
  }
  return {int_r / area, int_r2 / area};
}

PatchMoments discMoments(double area) {
  if (area <= 0) return {};
  return {2.0 / 3.0 * std::sqrt(area / kPi), area / (2 * kPi)};
}

PatchFriction patchFriction(const PairParams& p, double kt, double f_rep, const Vec3& n,
                            const Vec3& vt, double w_rel_n, double dt, double m_eff, double i_eff,
                            const PatchMoments& m, Vec3& slide, Vec3& twist) {
  PatchFriction out;
  rotateIntoPlane(slide, n);
  slide += vt * dt;
  const double k_tw = kt * m.mean_r2;
  double theta = m.any() ? twist.dot(n) + w_rel_n * dt : 0.0;  // carried to the new normal
  if (kt <= 0) {
    slide.setZero();
    twist.setZero();
    return out;
  }
  const Vec3 fs = -kt * slide;
  const double ms = -k_tw * theta;
  const double f_max = p.mu * std::max(f_rep, 0.0), m_max = f_max * m.mean_r;
  // The load on the limit ellipsoid: 1 on it.
  double load2 = 0;
  if (f_max > 0) {
    load2 = fs.squaredNorm() / (f_max * f_max);
    if (m.any()) load2 += (ms * ms) / (m_max * m_max);
  }
  if (f_max <= 0 || load2 > 1) {  // sliding: both springs cut back onto the limit
    const double cut = f_max > 0 ? 1 / std::sqrt(load2) : 0.0;
    slide *= cut;
    theta *= cut;
    twist = n * theta;
    out.force = -kt * slide;
    out.torque = -k_tw * theta;
    return out;
  }
  twist = n * theta;
  out.force = fs - 2 * p.zeta * std::sqrt(kt * m_eff) * vt;
  out.torque = ms - (m.any() ? 2 * p.zeta * std::sqrt(k_tw * i_eff) * w_rel_n : 0.0);
  return out;
}

}  // namespace facet
