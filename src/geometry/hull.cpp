// The hull is Qhull's (libqhull_r, the reentrant C library): it is robust against the
// nearly coplanar and nearly coincident points that fine tessellations are made of, and
// fast (n log n). Qhull merges facets closer to coplanar than the tolerance into polygons;
// we order each polygon's vertices and write the result in a canonical order (vertices by
// input index, faces by their smallest vertex), so that the same points always give the
// same polyhedron, whatever order Qhull found it in.
#include "geometry/hull.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace facet {
namespace {

// Qhull reports on a C stream; this one collects the text for the error message.
class MemoryStream {
 public:
  MemoryStream() : file_(open_memstream(&buf_, &size_)) {}
  ~MemoryStream() {
    if (file_) std::fclose(file_);
    std::free(buf_);
  }
  MemoryStream(const MemoryStream&) = delete;
  MemoryStream& operator=(const MemoryStream&) = delete;
  FILE* file() const { return file_ ? file_ : stderr; }
  std::string text() {
    if (!file_) return {};
    std::fflush(file_);
    return std::string(buf_, size_);
  }

 private:
  char* buf_ = nullptr;
  size_t size_ = 0;
  FILE* file_;
};

// The first line of Qhull's message that says what went wrong (it writes several pages).
std::string qhullReason(const std::string& text) {
  size_t at = text.find("QH");
  const size_t end = text.find('\n', at == std::string::npos ? 0 : at);
  std::string line = text.substr(at == std::string::npos ? 0 : at, end);
  return line.empty() ? std::string("no message") : line;
}

struct RawFace {
  std::vector<int> pts;  // input point indices, unordered
  Vec3 normal;
};

// Orders a convex polygon's points counter-clockwise seen along +normal.
void orderAround(const std::vector<Vec3>& p, const Vec3& normal, std::vector<int>* idx) {
  Vec3 c = Vec3::Zero();
  for (int i : *idx) c += p[i];
  c /= static_cast<double>(idx->size());
  const Vec3 u = (p[(*idx)[0]] - c).normalized();
  const Vec3 w = normal.cross(u);
  std::vector<std::pair<double, int>> byAngle;
  for (int i : *idx) byAngle.push_back({std::atan2((p[i] - c).dot(w), (p[i] - c).dot(u)), i});
  std::sort(byAngle.begin(), byAngle.end());
  for (size_t k = 0; k < byAngle.size(); ++k) (*idx)[k] = byAngle[k].second;
}

// One Qhull run over the points `ids` of `coords` (3 per point). Collects the facets (or,
// with `vertices`, only the vertex ids) as indices into `ids`. Returns Qhull's exit code
// and, on failure, the first line of its message in *why.
int runQhull(const std::vector<coordT>& coords, const std::vector<int>& ids, const char* flags,
             std::vector<RawFace>* faces, std::vector<int>* vertices, std::string* why) {
  std::vector<coordT> sub;
  sub.reserve(3 * ids.size());
  for (int i : ids) sub.insert(sub.end(), &coords[3 * i], &coords[3 * i] + 3);
  qhT qh_storage;
  qhT* qh = &qh_storage;
  MemoryStream errors;
  qh_zero(qh, errors.file());
  char flag_copy[96];
  std::snprintf(flag_copy, sizeof flag_copy, "%s", flags);
  const int code = qh_new_qhull(qh, 3, static_cast<int>(ids.size()), sub.data(), False, flag_copy,
                                nullptr, errors.file());
  if (code == 0) {
    facetT* facet;
    vertexT *vertex, **vertexp;
    if (vertices) {
      FORALLvertices vertices->push_back(ids[qh_pointid(qh, vertex->point)]);
    } else {
      FORALLfacets {
        RawFace f;
        // Qhull's hyperplane is normal . x + offset = 0, normal outward.
        f.normal = Vec3(facet->normal[0], facet->normal[1], facet->normal[2]);
        FOREACHvertex_(facet->vertices) f.pts.push_back(ids[qh_pointid(qh, vertex->point)]);
        faces->push_back(std::move(f));
      }
    }
  } else {
    *why = qhullReason(errors.text());
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return code;
}

}  // namespace

HullResult convexHull(const std::vector<Vec3>& pts, double rel_tol, int max_vertices) {
  const int n = static_cast<int>(pts.size());
  if (n < 4) throw HullError("needs at least 4 points, got " + std::to_string(n));
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) {
    if (!p.allFinite()) throw HullError("a point is not a finite number");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double scale = (hi - lo).norm();
  if (!(scale > 0) || !std::isfinite(scale)) throw HullError("points are all equal");
  const double eps = rel_tol * scale;

  // Qhull works in coordinates centred on the box, so that its roundoff estimates are sharp.
  const Vec3 mid = 0.5 * (lo + hi);
  std::vector<coordT> coords(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + k] = pts[i][k] - mid[k];
  std::vector<int> ids(n);
  for (int i = 0; i < n; ++i) ids[i] = i;

  std::string why;
  // Merging is slow (quadratic) when thousands of hull points lie on one plane, as on a
  // finely segmented cylinder's caps. For large inputs a first pass without merging
  // (QJ: joggled input, simplicial output, no merges; QR-2: no rotation, a fixed seed)
  // keeps the candidate corners, a superset of the true ones, and counts them.
  if (n > kHullPrepass) {
    std::vector<int> kept;
    if (runQhull(coords, ids, "qhull QJ QR-2", nullptr, &kept, &why) == 0) {
      std::sort(kept.begin(), kept.end());
      if (max_vertices > 0 && static_cast<int>(kept.size()) > max_vertices)
        throw HullTooLarge(static_cast<int>(kept.size()));
      if (kept.size() >= 4) ids = std::move(kept);
    }
  }
  // C-eps: merge facets whose centrums are within eps of their neighbours (coplanar
  // triangles become one polygon; points within eps of the hull are not vertices).
  char flags[64];
  std::snprintf(flags, sizeof flags, "qhull C-%.17g", eps);
  std::vector<RawFace> raw;
  if (runQhull(coords, ids, flags, &raw, nullptr, &why) != 0) {
    if (why.find("QH6154") != std::string::npos || why.find("QH6271") != std::string::npos ||
        why.find("flat") != std::string::npos || why.find("initial simplex") != std::string::npos)
      throw HullError("points are coplanar or collinear (flat, no volume): " + why);
    throw HullError("Qhull failed: " + why);
  }

  for (RawFace& f : raw) orderAround(pts, f.normal, &f.pts);
  // A vertex that lies on a straight edge in every face around it is not a corner: drop it.
  std::map<int, std::pair<int, int>> faces_collinear;  // point -> (faces, faces where collinear)
  for (const RawFace& f : raw) {
    const int m = static_cast<int>(f.pts.size());
    for (int k = 0; k < m; ++k) {
      const Vec3& a = pts[f.pts[(k + m - 1) % m]];
      const Vec3& b = pts[f.pts[k]];
      const Vec3& c = pts[f.pts[(k + 1) % m]];
      auto& fc = faces_collinear[f.pts[k]];
      ++fc.first;
      if ((b - a).cross(c - b).dot(f.normal) <= eps * (c - a).norm()) ++fc.second;
    }
  }
  std::map<int, int> remap;  // input index -> output index, in input order
  for (const auto& [p, fc] : faces_collinear)
    if (fc.second < fc.first) remap.emplace(p, 0);
  HullResult out;
  for (auto& [p, slot] : remap) {
    slot = static_cast<int>(out.verts.size());
    out.verts.push_back(pts[p]);
  }
  for (const RawFace& f : raw) {
    HullFace h;
    for (int p : f.pts) {
      auto it = remap.find(p);
      if (it != remap.end()) h.verts.push_back(it->second);
    }
    if (h.verts.size() < 3) continue;
    std::rotate(h.verts.begin(), std::min_element(h.verts.begin(), h.verts.end()), h.verts.end());
    h.normal = f.normal;
    for (int v : h.verts) h.offset += h.normal.dot(out.verts[v]);
    h.offset /= static_cast<double>(h.verts.size());
    out.faces.push_back(std::move(h));
  }
  std::sort(out.faces.begin(), out.faces.end(),
            [](const HullFace& a, const HullFace& b) { return a.verts < b.verts; });
  return out;
}

}  // namespace facet
