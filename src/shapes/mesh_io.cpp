#include "shapes/mesh_io.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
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

// facet reads PLY itself: assimp's PLY reader trusts the header (a binary header on an
// ASCII body, a face index past the vertices or a list of two crash it; a file without
// end_header makes it spin), and a check beside it can disagree with it on where a
// binary body starts. This reader takes a file (by its name or its magic) line by line and
// byte by byte as the format says, checks every count and index, and keeps the vertices
// and the faces.
class PlyReader {
 public:
  PlyReader(const std::string& path, const std::string& data) : path_(path), data_(data) {}

  std::vector<Vec3> verts;              // (file units)
  std::vector<std::vector<int>> faces;  // vertex indices, as the file orders them

  void run() {
    header();
    if (format_ == "ascii") {
      body(&PlyReader::asciiValue);
      return;
    }
    const size_t look = std::min<size_t>(256, data_.size() - pos_);
    const bool text =
        look > 0 && std::all_of(data_.begin() + pos_, data_.begin() + pos_ + look, [](char c) {
          return std::isprint(static_cast<unsigned char>(c)) ||
                 std::isspace(static_cast<unsigned char>(c));
        });
    if (text)
      bad("the header says " + format_ + " but the body is ASCII text (write 'format ascii 1.0')");
    body(&PlyReader::binaryValue);
  }

 private:
  struct Property {
    std::string name, type, count_type;  // count_type set for a list
  };
  struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
  };

  [[noreturn]] void bad(const std::string& why) const { fail(path_, "bad PLY file: " + why); }

  static int typeSize(const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" ||
        t == "float32")
      return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  }

  void header() {
    // The header is lines of text ending in a line 'end_header' of its own.
    size_t end = std::string::npos;
    for (size_t at = data_.find("\nend_header"); at != std::string::npos && at < (1 << 20);
         at = data_.find("\nend_header", at + 1)) {
      const size_t after = at + 11;
      if (after < data_.size() && (data_[after] == '\n' || data_[after] == '\r')) {
        end = at + 1;
        break;
      }
    }
    if (end == std::string::npos)
      bad("no 'end_header' line in the first megabyte (a truncated or damaged header)");
    for (size_t k = 0; k < end; ++k) {
      const unsigned char c = static_cast<unsigned char>(data_[k]);
      if (!(std::isprint(c) || c == '\n' || c == '\r' || c == '\t'))
        bad("the header holds a byte that is not text, at byte " + std::to_string(k));
    }
    size_t eol = data_.find('\n', end);
    if (eol == std::string::npos) bad("nothing follows 'end_header'");
    pos_ = eol + 1;
    std::istringstream in(data_.substr(0, end));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream w(line);
      std::string key;
      w >> key;
      if (n == 1) {
        if (key != "ply") bad("the first line is not 'ply'");
        continue;
      }
      const std::string at = " (header line " + std::to_string(n) + ": '" + line + "')";
      // Every line but a comment has exactly its words.
      const auto words = [&](int want) {
        std::istringstream c(line);
        std::string t;
        int have = 0;
        while (c >> t) ++have;
        if (have != want)
          bad("'" + key + "' takes " + std::to_string(want - 1) + " words after it" + at);
      };
      if (key == "format") {
        words(3);
        w >> format_;
        if (format_ != "ascii" && format_ != "binary_little_endian" &&
            format_ != "binary_big_endian")
          bad("unknown format '" + format_ +
              "', expected ascii, binary_little_endian or "
              "binary_big_endian" +
              at);
      } else if (key == "element") {
        words(3);
        Element e;
        if (!(w >> e.name >> e.count)) bad("an element needs a name and a count" + at);
        elements_.push_back(e);
      } else if (key == "property") {
        if (elements_.empty()) bad("a property before any element" + at);
        Property p;
        std::string t;
        w >> t;
        if (t == "list") {
          words(5);
          w >> p.count_type >> p.type >> p.name;
          if (!typeSize(p.count_type) || !typeSize(p.type)) bad("unknown list type" + at);
        } else {
          words(3);
          p.type = t;
          w >> p.name;
          if (!typeSize(p.type)) bad("unknown property type '" + t + "'" + at);
        }
        elements_.back().props.push_back(p);
      } else if (key != "comment" && key != "obj_info" && !key.empty()) {
        bad("unknown header keyword '" + key + "'" + at);
      }
    }
    if (format_.empty()) bad("no 'format' line in the header");
    bool hasVertex = false;
    for (const Element& e : elements_) {
      if (e.name == "vertex") {
        hasVertex = true;
        vertices_ = e.count;
        for (const char* c : {"x", "y", "z"}) {
          const auto has = [&](const Property& p) { return p.name == c && p.count_type.empty(); };
          if (std::none_of(e.props.begin(), e.props.end(), has))
            bad(std::string("the vertex element has no scalar property '") + c + "'");
        }
      }
      if (e.name == "face" && std::none_of(e.props.begin(), e.props.end(), [](const Property& p) {
            return !p.count_type.empty() &&
                   (p.name == "vertex_indices" || p.name == "vertex_index");
          }))
        bad("the face element has no list property 'vertex_indices'");
    }
    if (!hasVertex) bad("no 'element vertex' in the header");
    // Every element record takes at least one byte: refuse counts the file cannot hold
    // before anything is allocated for them.
    for (const Element& e : elements_) {
      uint64_t rec = 0;
      for (const Property& p : e.props) rec += p.count_type.empty() ? typeSize(p.type) : 1;
      if (e.count > data_.size() || (rec > 0 && e.count > (data_.size() - pos_) / rec + 1))
        bad("the header declares " + std::to_string(e.count) + " " + e.name + " records, more " +
            "than the file's " + std::to_string(data_.size()) + " bytes can hold");
    }
  }

  // Each reads one value of type t at pos_ and returns it as a double. ASCII keeps to the
  // line: a record is one line, as assimp reads it, with plain decimal numbers only.
  double asciiValue(const std::string&) {
    while (pos_ < data_.size() &&
           (data_[pos_] == ' ' || data_[pos_] == '\t' || data_[pos_] == '\r'))
      ++pos_;
    if (pos_ >= data_.size()) short_body();
    if (data_[pos_] == '\n') bad("a record has too few values on its line (" + at() + ")");
    const size_t end = data_.find_first_of(" \t\r\n", pos_);
    const std::string token = data_.substr(pos_, end == std::string::npos ? end : end - pos_);
    char* stop = nullptr;
    const double v = std::strtod(token.c_str(), &stop);
    if (token.find_first_not_of("0123456789+-.eE") != std::string::npos ||
        stop != token.c_str() + token.size() || !std::isfinite(v))
      bad("'" + token.substr(0, 40) + "' is not a finite decimal number (" + at() + ")");
    pos_ += token.size();
    return v;
  }

  // A value read from the file, for messages: any double, however large, without a cast.
  static std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
  }

  // Where pos_ is, for messages: the body's line (ASCII) or byte.
  std::string at() const {
    if (format_ != "ascii") return "byte " + std::to_string(pos_);
    return "line " + std::to_string(1 + std::count(data_.begin(), data_.begin() + pos_, '\n'));
  }

  double binaryValue(const std::string& t) {
    const int n = typeSize(t);
    if (pos_ + n > data_.size()) short_body();
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (format_ == "binary_big_endian") std::reverse(b, b + n);
    auto as = [&](auto v) {
      std::memcpy(&v, b, sizeof v);
      const double d = static_cast<double>(v);
      if (!std::isfinite(d))
        bad("a " + t + " value that is not a finite number (" + std::to_string(d) + ", " + at() +
            ")");
      return d;
    };
    if (t == "char" || t == "int8") return as(int8_t());
    if (t == "uchar" || t == "uint8") return as(uint8_t());
    if (t == "short" || t == "int16") return as(int16_t());
    if (t == "ushort" || t == "uint16") return as(uint16_t());
    if (t == "int" || t == "int32") return as(int32_t());
    if (t == "uint" || t == "uint32") return as(uint32_t());
    if (t == "float" || t == "float32") return as(float());
    return as(double());
  }

  [[noreturn]] void short_body() const {
    bad("the body ends before the " + format_ +
        " records its header declares (a truncated file, or a body in another format than "
        "the header says)");
  }

  void body(double (PlyReader::*value)(const std::string&)) {
    const bool ascii = format_ == "ascii";
    for (const Element& e : elements_)
      for (uint64_t r = 0; r < e.count; ++r) {
        if (ascii)  // blank lines between records
          while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_])))
            ++pos_;
        record(value, e, r);
        if (!ascii) continue;
        while (pos_ < data_.size() &&
               (data_[pos_] == ' ' || data_[pos_] == '\t' || data_[pos_] == '\r'))
          ++pos_;
        if (pos_ < data_.size() && data_[pos_] != '\n')
          bad(e.name + " " + std::to_string(r) + " has more values on its line than its " +
              std::to_string(e.props.size()) + " properties (" + at() + ")");
      }
  }

  void record(double (PlyReader::*value)(const std::string&), const Element& e, uint64_t r) {
    const bool vertex = e.name == "vertex", face = e.name == "face";
    Vec3 x = Vec3::Zero();
    if (face) faces.emplace_back();
    for (const Property& p : e.props) {
      if (p.count_type.empty()) {
        const double v = (this->*value)(p.type);
        if (vertex && p.name.size() == 1 && p.name[0] >= 'x' && p.name[0] <= 'z')
          x[p.name[0] - 'x'] = v;
        continue;
      }
      const bool indices = face && (p.name == "vertex_indices" || p.name == "vertex_index");
      const double n = (this->*value)(p.count_type);
      if (!(n >= 0) || n != std::floor(n) || n > 1e6)
        bad("a list length of " + number(n) + " in " + e.name + " " + std::to_string(r));
      if (indices && n < 3)
        bad("face " + std::to_string(r) + " has " + std::to_string(static_cast<int>(n)) +
            " vertices; a face needs at least 3 (" + at() + ")");
      for (int k = 0; k < static_cast<int>(n); ++k) {
        const double v = (this->*value)(p.type);
        if (!indices) continue;
        if (v < 0 || v >= static_cast<double>(vertices_) || v != std::floor(v))
          bad("face " + std::to_string(r) + " uses vertex " + number(v) + ", but there are " +
              std::to_string(vertices_) + " vertices (numbered from 0)");
        faces.back().push_back(static_cast<int>(v));
      }
    }
    if (vertex) verts.push_back(x);
  }

  const std::string& path_;
  const std::string& data_;
  std::string format_;
  std::vector<Element> elements_;
  uint64_t vertices_ = 0;
  size_t pos_ = 0;
};

// Reads `path` if it is a PLY file (by name or magic) into *reader; false for other files.
bool readPly(const std::string& path, std::unique_ptr<PlyReader>* reader, std::string* data) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  // assimp takes a file for PLY by its name or by these three letters: so does facet.
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (std::string(magic, 3) != "ply" && ext != ".ply") return false;
  std::ostringstream all;
  all << std::ifstream(path, std::ios::binary).rdbuf();
  *data = all.str();
  *reader = std::make_unique<PlyReader>(path, *data);
  (*reader)->run();
  return true;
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

  std::vector<Vec3> raw;
  std::vector<std::array<int, 3>> rawTris;
  std::unique_ptr<PlyReader> ply;
  std::string plyData;
  if (readPly(path, &ply, &plyData)) {
    for (const Vec3& v : ply->verts) raw.push_back(scale * v);
    for (const std::vector<int>& f : ply->faces)  // polygons as fans, as assimp does
      for (size_t k = 2; k < f.size(); ++k) rawTris.push_back({f[0], f[k - 1], f[k]});
  } else {
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // DropNormals lets ASCII STL corners weld (their per-face normals keep them apart).
    const aiScene* scene = importer.ReadFile(
        path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_DropNormals |
                  aiProcess_PreTransformVertices | aiProcess_SortByPType);
    if (!scene) fail(path, std::string("cannot be read as a mesh: ") + importer.GetErrorString());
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
