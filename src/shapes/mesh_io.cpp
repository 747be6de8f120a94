#include "shapes/mesh_io.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "geometry/hull.h"
#include "geometry/mass_properties.h"
#include "io/files.h"

namespace facet {
namespace {

constexpr const char* kCoreTag = "facet-core rounding_radius_m";
// Coordinates in mesh files carry 6-7 significant digits (ASCII) or float32 (binary STL).
constexpr double kWeldRelTol = 1e-9;
constexpr double kHullRelTol = 2e-6;

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw MeshError(path + ": " + why);
}

// Merges vertices closer than tol (sweep over x-sorted points). Returns the new index of each.
std::vector<int> weld(const std::vector<Vec3>& p, double tol, std::vector<Vec3>* out) {
  const int n = static_cast<int>(p.size());
  std::vector<int> order(n), id(n, -1);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p[a].x() < p[b].x(); });
  out->clear();
  for (int i = 0; i < n; ++i) {
    const int a = order[i];
    if (id[a] >= 0) continue;
    id[a] = static_cast<int>(out->size());
    out->push_back(p[a]);
    for (int j = i + 1; j < n && p[order[j]].x() - p[a].x() <= tol; ++j)
      if (id[order[j]] < 0 && (p[order[j]] - p[a]).norm() <= tol) id[order[j]] = id[a];
  }
  return id;
}

double signedVolume(const TriangleMesh& m, const std::vector<int>& tris) {
  double v = 0;
  for (int t : tris) {
    const auto& f = m.tris[t];
    v += m.verts[f[0]].dot(m.verts[f[1]].cross(m.verts[f[2]])) / 6;
  }
  return v;
}

// Makes the winding consistent in each connected shell and outward (positive volume).
// Returns how many triangles were turned. Throws for a non-orientable surface.
int orientOutward(const std::string& path, TriangleMesh& m) {
  const int nt = static_cast<int>(m.tris.size());
  std::map<std::pair<int, int>, std::vector<int>> byEdge;  // undirected edge -> triangles
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = m.tris[t][k], b = m.tris[t][(k + 1) % 3];
      byEdge[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  std::vector<char> flip(nt, 0), seen(nt, 0);
  auto runs = [&](int t, int a, int b) {  // does t (as flipped or not) run a -> b?
    for (int k = 0; k < 3; ++k) {
      const int u = m.tris[t][k], v = m.tris[t][(k + 1) % 3];
      if (u == a && v == b) return !flip[t];
      if (u == b && v == a) return static_cast<bool>(flip[t]);
    }
    return false;
  };
  int turned = 0;
  for (int seed = 0; seed < nt; ++seed) {
    if (seen[seed]) continue;
    std::vector<int> shell = {seed}, stack = {seed};
    seen[seed] = 1;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        int a = m.tris[t][k], b = m.tris[t][(k + 1) % 3];
        if (flip[t]) std::swap(a, b);
        for (int u : byEdge[{std::min(a, b), std::max(a, b)}]) {
          if (u == t) continue;
          const bool same = runs(u, a, b);  // a consistent neighbour runs b -> a
          if (!seen[u]) {
            seen[u] = 1;
            flip[u] = same ? 1 : 0;
            shell.push_back(u);
            stack.push_back(u);
          } else if (same) {
            fail(path, "the surface is not orientable (no consistent inside and outside)");
          }
        }
      }
    }
    for (int t : shell)
      if (flip[t]) std::swap(m.tris[t][1], m.tris[t][2]);
    if (signedVolume(m, shell) < 0)
      for (int t : shell) std::swap(m.tris[t][1], m.tris[t][2]), flip[t] = !flip[t];
    for (int t : shell) turned += flip[t];
  }
  return turned;
}

void readCoreTag(const std::string& path, double scale, MeshShape* s) {
  std::ifstream in(path);
  std::string line;
  for (int n = 0; n < 50 && std::getline(in, line); ++n) {
    if (line.empty() || line[0] != '#') continue;
    const auto at = line.find(kCoreTag);
    if (at == std::string::npos) continue;
    std::istringstream v(line.substr(at + std::string(kCoreTag).size()));
    double r = -1;
    if (!(v >> r) || !(r > 0)) fail(path, "bad '" + std::string(kCoreTag) + "' header: " + line);
    s->rounding_radius = r * scale;
    s->declares_core = true;
    return;
  }
}

}  // namespace

TriangleMesh readTriangleMesh(const std::string& path, double scale, int* file_vertices,
                              bool closed) {
  namespace fs = std::filesystem;
  if (!(scale > 0) || !std::isfinite(scale))
    fail(path,
         "scale must be a positive number (file units to metres), got " + std::to_string(scale));
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "no such file");
  if (!fs::is_regular_file(path, ec)) fail(path, "not a regular file");
  if (!std::ifstream(path).good()) fail(path, "cannot be opened for reading");
  if (fs::file_size(path, ec) == 0) fail(path, "the file is empty");

  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // DropNormals lets ASCII STL corners weld (their per-face normals keep them apart otherwise).
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_DropNormals |
                aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!scene) fail(path, std::string("cannot be read as a mesh: ") + importer.GetErrorString());

  std::vector<Vec3> raw;
  std::vector<std::array<int, 3>> rawTris;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* am = scene->mMeshes[mi];
    const int base = static_cast<int>(raw.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& q = am->mVertices[v];
      raw.push_back(scale * Vec3(q.x, q.y, q.z));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& af = am->mFaces[f];
      if (af.mNumIndices != 3) continue;
      rawTris.push_back({base + static_cast<int>(af.mIndices[0]),
                         base + static_cast<int>(af.mIndices[1]),
                         base + static_cast<int>(af.mIndices[2])});
    }
  }
  if (file_vertices) *file_vertices = static_cast<int>(raw.size());
  if (rawTris.empty()) fail(path, "contains no triangles (empty mesh, or only points and lines)");
  for (const Vec3& p : raw)
    if (!p.allFinite()) fail(path, "has a vertex that is not a finite number");

  Vec3 lo = raw[0], hi = raw[0];
  for (const Vec3& p : raw) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  TriangleMesh m;
  const std::vector<int> id = weld(raw, kWeldRelTol * (hi - lo).norm(), &m.verts);
  std::set<std::array<int, 3>> seenTri;
  for (const auto& t : rawTris) {
    std::array<int, 3> w = {id[t[0]], id[t[1]], id[t[2]]};
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;  // collapsed by welding
    std::array<int, 3> key = w;
    std::sort(key.begin(), key.end());
    if (!seenTri.insert(key).second) continue;  // the same triangle twice
    m.tris.push_back(w);
  }
  if (!closed) {
    if (m.tris.empty()) fail(path, "has no non-degenerate triangles");
    return m;
  }
  if (m.verts.size() < 4)
    fail(path, "has only " + std::to_string(m.verts.size()) +
                   " distinct vertices; a solid needs at least 4");
  if (m.tris.size() < 4)
    fail(path, "has only " + std::to_string(m.tris.size()) +
                   " non-degenerate triangles; a closed solid needs at least 4");

  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : m.tris)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      uses[{std::min(a, b), std::max(a, b)}]++;
    }
  int open = 0, over = 0;
  for (const auto& [e, n] : uses) open += n == 1, over += n > 2;
  if (open)
    fail(path, "the mesh is open: " + std::to_string(open) +
                   " edges border only one triangle (a particle needs a closed surface)");
  if (over)
    fail(path, std::to_string(over) +
                   " edges are shared by more than two triangles (not a manifold surface)");
  return m;
}

MeshShape loadMeshShape(const std::string& path, double scale) {
  MeshShape s;
  s.path = path;
  TriangleMesh m = readTriangleMesh(path, scale, &s.file_vertices);
  s.welded_vertices = static_cast<int>(m.verts.size());
  s.triangles = static_cast<int>(m.tris.size());
  const int turned = orientOutward(path, m);
  if (turned == s.triangles)
    s.warnings.push_back("the triangles were wound inward (mirrored); turned outward");
  else if (turned > 0)
    s.warnings.push_back(std::to_string(turned) + " of " + std::to_string(s.triangles) +
                         " triangles were wound against their neighbours; turned outward");
  std::vector<int> all(m.tris.size());
  std::iota(all.begin(), all.end(), 0);
  s.mesh_volume = signedVolume(m, all);
  const auto tooMany = [&](int n, const char* about) {
    fail(path, std::string("its convex hull keeps ") + about + std::to_string(n) +
                   " vertices; a particle may have at most " + std::to_string(kMaxHullVertices) +
                   " (a contact's cost grows with them): simplify the mesh (decimate it in a "
                   "mesh editor) before using it as a particle");
  };
  try {
    s.hull = ConvexPolyhedron::fromPoints(m.verts, kHullRelTol, kMaxHullVertices);
  } catch (const HullTooLarge& e) {
    tooMany(e.corners, "about ");
  } catch (const HullError& e) {
    fail(path, std::string("degenerate mesh, no volume: ") + e.what());
  }
  s.hull_vertices = static_cast<int>(s.hull.verts().size());
  if (s.hull_vertices > kMaxHullVertices) tooMany(s.hull_vertices, "");
  if (s.hull_vertices > kManyHullVertices)
    s.warnings.push_back("its convex hull keeps " + std::to_string(s.hull_vertices) +
                         " vertices (a die has 4 to 12): every contact with it costs in "
                         "proportion; a simplified mesh runs faster");
  s.hull_volume = polyhedronMoments(s.hull).volume;
  if (!(s.mesh_volume > 1e-6 * s.hull_volume))
    fail(path, "encloses no volume (flat or self-cancelling surface)");
  const double added = s.hull_volume - s.mesh_volume;
  if (added > 1e-5 * s.hull_volume) {
    std::ostringstream w;
    w << std::setprecision(3) << "the mesh is not convex; its convex hull, used as the shape, adds "
      << added << " m^3 (" << 100 * added / s.mesh_volume << " % of the mesh's " << s.mesh_volume
      << " m^3)";
    s.warnings.push_back(w.str());
  }
  readCoreTag(path, scale, &s);
  return s;
}

void writeObj(const std::string& path, const ConvexPolyhedron& p,
              const std::vector<std::string>& header, double rounding_radius) {
  std::ostringstream out;
  for (const std::string& h : header) out << "# " << h << "\n";
  if (rounding_radius > 0)
    out << "# " << kCoreTag << " " << std::setprecision(17) << rounding_radius << "\n";
  out << std::setprecision(17);
  for (const Vec3& v : p.verts()) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const PolyFace& f : p.faces()) {
    out << "f";
    for (int v : f.verts) out << " " << v + 1;
    out << "\n";
  }
  try {
    writeFileAtomic(path, out.str());
  } catch (const std::exception& e) {
    throw MeshError(e.what());
  }
}

}  // namespace facet
