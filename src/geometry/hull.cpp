#include "geometry/hull.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace facet {
namespace {

struct Tri {
  int v[3];
  Vec3 n;
  double d;
  bool alive = true;
};

Tri makeTri(const std::vector<Vec3>& p, int a, int b, int c) {
  Tri t{{a, b, c}, Vec3::Zero(), 0.0};
  Vec3 n = (p[b] - p[a]).cross(p[c] - p[a]);
  t.n = n.normalized();
  t.d = t.n.dot(p[a]);
  return t;
}

}  // namespace

HullResult convexHull(const std::vector<Vec3>& pts, double rel_tol) {
  const int n = static_cast<int>(pts.size());
  if (n < 4) throw HullError("needs at least 4 points, got " + std::to_string(n));
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double scale = (hi - lo).norm();
  if (!(scale > 0) || !std::isfinite(scale)) throw HullError("points are all equal or not finite");
  const double eps = rel_tol * scale;

  // Initial tetrahedron from extreme points.
  int i0 = 0, i1 = -1, i2 = -1, i3 = -1;
  for (int i = 0; i < n; ++i)
    if (pts[i].x() < pts[i0].x()) i0 = i;
  double best = 0;
  for (int i = 0; i < n; ++i) {
    double d = (pts[i] - pts[i0]).norm();
    if (d > best) best = d, i1 = i;
  }
  if (i1 < 0 || best <= eps) throw HullError("points are all (nearly) equal");
  best = 0;
  const Vec3 dir = (pts[i1] - pts[i0]).normalized();
  for (int i = 0; i < n; ++i) {
    double d = (pts[i] - pts[i0]).cross(dir).norm();
    if (d > best) best = d, i2 = i;
  }
  if (i2 < 0 || best <= eps) throw HullError("points are collinear (degenerate, no volume)");
  const Vec3 pn = (pts[i1] - pts[i0]).cross(pts[i2] - pts[i0]).normalized();
  best = 0;
  for (int i = 0; i < n; ++i) {
    double d = std::abs(pn.dot(pts[i] - pts[i0]));
    if (d > best) best = d, i3 = i;
  }
  if (i3 < 0 || best <= eps) throw HullError("points are coplanar (flat, no volume)");

  std::vector<Tri> tris;
  if (pn.dot(pts[i3] - pts[i0]) > 0) std::swap(i1, i2);
  tris.push_back(makeTri(pts, i0, i1, i2));
  tris.push_back(makeTri(pts, i0, i3, i1));
  tris.push_back(makeTri(pts, i1, i3, i2));
  tris.push_back(makeTri(pts, i2, i3, i0));

  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (int pi : order) {
    if (pi == i0 || pi == i1 || pi == i2 || pi == i3) continue;
    const Vec3& p = pts[pi];
    std::vector<int> visible;
    for (int t = 0; t < static_cast<int>(tris.size()); ++t)
      if (tris[t].alive && tris[t].n.dot(p) - tris[t].d > eps) visible.push_back(t);
    if (visible.empty()) continue;
    // Horizon: directed edges of visible triangles whose twin is not visible.
    std::map<std::pair<int, int>, int> edgeCount;
    for (int t : visible)
      for (int k = 0; k < 3; ++k) edgeCount[{tris[t].v[k], tris[t].v[(k + 1) % 3]}]++;
    std::vector<std::pair<int, int>> horizon;
    for (const auto& [e, c] : edgeCount)
      if (!edgeCount.count({e.second, e.first})) horizon.push_back(e);
    for (int t : visible) tris[t].alive = false;
    for (const auto& e : horizon) tris.push_back(makeTri(pts, e.first, e.second, pi));
  }

  // Merge coplanar triangles into polygon faces.
  std::vector<Tri> alive;
  for (const Tri& t : tris)
    if (t.alive) alive.push_back(t);
  std::vector<int> group(alive.size(), -1);
  std::vector<std::vector<int>> groups;
  for (size_t a = 0; a < alive.size(); ++a) {
    if (group[a] >= 0) continue;
    group[a] = static_cast<int>(groups.size());
    groups.push_back({static_cast<int>(a)});
    for (size_t b = a + 1; b < alive.size(); ++b) {
      if (group[b] >= 0) continue;
      bool coplanar = alive[a].n.dot(alive[b].n) > 1 - std::max(1e-9, rel_tol) &&
                      std::abs(alive[a].d - alive[b].d) < eps;
      if (coplanar) {
        group[b] = group[a];
        groups.back().push_back(static_cast<int>(b));
      }
    }
  }

  HullResult out;
  std::map<int, int> remap;
  for (const auto& g : groups) {
    // Boundary of the merged region: directed edges without a twin inside the group.
    std::map<std::pair<int, int>, int> ec;
    Vec3 nsum = Vec3::Zero();
    for (int t : g) {
      nsum += alive[t].n;
      for (int k = 0; k < 3; ++k) ec[{alive[t].v[k], alive[t].v[(k + 1) % 3]}]++;
    }
    std::map<int, int> next;
    for (const auto& [e, c] : ec)
      if (!ec.count({e.second, e.first})) next[e.first] = e.second;
    std::vector<int> loop;
    int start = next.begin()->first, cur = start;
    do {
      loop.push_back(cur);
      cur = next[cur];
    } while (cur != start && loop.size() <= next.size());
    const Vec3 nrm = nsum.normalized();
    // Drop collinear boundary vertices.
    std::vector<int> poly;
    const int m = static_cast<int>(loop.size());
    for (int k = 0; k < m; ++k) {
      const Vec3& a = pts[loop[(k + m - 1) % m]];
      const Vec3& b = pts[loop[k]];
      const Vec3& c = pts[loop[(k + 1) % m]];
      if ((b - a).cross(c - b).dot(nrm) > eps * (c - a).norm()) poly.push_back(loop[k]);
    }
    HullFace f;
    for (int v : poly) {
      auto it = remap.find(v);
      if (it == remap.end()) {
        it = remap.emplace(v, static_cast<int>(out.verts.size())).first;
        out.verts.push_back(pts[v]);
      }
      f.verts.push_back(it->second);
    }
    f.normal = nrm;
    f.offset = 0;
    for (int v : f.verts) f.offset += nrm.dot(out.verts[v]);
    f.offset /= static_cast<double>(f.verts.size());
    out.faces.push_back(f);
  }
  return out;
}

}  // namespace facet
