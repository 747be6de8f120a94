#include "io/vtp.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <sstream>

#include "io/files.h"

namespace facet {
namespace {

static_assert(sizeof(double) == 8, "Float64");

bool littleEndian() {
  const uint16_t one = 1;
  unsigned char c;
  std::memcpy(&c, &one, 1);
  return c == 1;
}

// The XML part and the appended binary block of one PolyData file: each array is its byte
// count (UInt64) and its values, at an offset counted from the block's start.
class VtpFile {
 public:
  template <class T>
  void array(std::ostringstream& xml, const char* type, const std::string& name, int components,
             const std::vector<T>& v) {
    xml << "<DataArray type=\"" << type << "\"" << (name.empty() ? "" : " Name=\"" + name + "\"")
        << " NumberOfComponents=\"" << components << "\" format=\"appended\" offset=\""
        << data_.size() << "\"/>\n";
    const uint64_t bytes = v.size() * sizeof(T);
    data_.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    data_.append(reinterpret_cast<const char*>(v.data()), bytes);
  }
  std::string finish(const std::string& piece, const std::string& comment) const {
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n<!-- " << comment << " -->\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\""
      << (littleEndian() ? "LittleEndian" : "BigEndian") << "\" header_type=\"UInt64\">\n"
      << "<PolyData>\n"
      << piece << "</PolyData>\n<AppendedData encoding=\"raw\">\n_";
    return o.str() + data_ + "\n</AppendedData>\n</VTKFile>\n";
  }

 private:
  std::string data_;
};

// A ball of radius r: 18 vertices, 8 triangles at each pole and 16 quads between, split.
void ball(double r, std::vector<Vec3>& verts, std::vector<std::vector<int>>& faces) {
  const int nl = 4, nm = 8;
  verts.push_back({0, 0, r});
  for (int a = 1; a < nl; ++a)
    for (int c = 0; c < nm; ++c) {
      const double th = kPi * a / nl, ph = 2 * kPi * c / nm;
      verts.push_back(r *
                      Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  verts.push_back({0, 0, -r});
  const int last = static_cast<int>(verts.size()) - 1;
  for (int c = 0; c < nm; ++c) faces.push_back({0, 1 + c, 1 + (c + 1) % nm});
  for (int a = 0; a + 1 < nl - 1; ++a)
    for (int c = 0; c < nm; ++c) {
      const int p = 1 + a * nm + c, q = 1 + a * nm + (c + 1) % nm;
      faces.push_back({p, p + nm, q + nm, q});
    }
  for (int c = 0; c < nm; ++c)
    faces.push_back({last, 1 + (nl - 2) * nm + (c + 1) % nm, 1 + (nl - 2) * nm + c});
}

std::string timeComment(const char* what, double t) {
  std::ostringstream o;
  o << std::setprecision(17) << "facet " << what << " at t = " << t << " s (m, m/s, rad/s, N)";
  return o.str();
}

}  // namespace

void writeParticlesVtp(const std::string& path, const Model& m, const State& s,
                       const std::vector<int>& set_of) {
  std::vector<double> points, vel, spin, speed, orient;
  std::vector<int64_t> conn, offsets;
  std::vector<int32_t> id, set, kind;
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    const Body& b = m.bodies[i];
    if (b.mobility != Mobility::Dynamic || !s.active[i]) continue;
    const Shape& sh = m.shapes[b.shape];
    std::vector<Vec3> verts;
    std::vector<std::vector<int>> faces;
    if (sh.type == ShapeType::Polyhedron) {
      verts = sh.core.verts();
      for (const PolyFace& f : sh.core.faces()) faces.push_back(f.verts);
    } else {
      ball(sh.sweep_radius, verts, faces);
    }
    const int64_t first = static_cast<int64_t>(points.size() / 3);
    const Mat3 R = s.q[i].toRotationMatrix();
    for (const Vec3& v : verts) {
      const Vec3 x = s.x[i] + R * v;
      points.insert(points.end(), {x.x(), x.y(), x.z()});
    }
    for (const auto& f : faces) {
      for (int v : f) conn.push_back(first + v);
      offsets.push_back(static_cast<int64_t>(conn.size()));
      id.push_back(static_cast<int32_t>(i));
      set.push_back(i < set_of.size() ? set_of[i] : -1);
      kind.push_back(sh.type == ShapeType::Polyhedron ? 0 : sh.type == ShapeType::Sphere ? 1 : 2);
      vel.insert(vel.end(), {s.v[i].x(), s.v[i].y(), s.v[i].z()});
      spin.insert(spin.end(), {s.w[i].x(), s.w[i].y(), s.w[i].z()});
      speed.push_back(s.v[i].norm());
      orient.insert(orient.end(), {s.q[i].w(), s.q[i].x(), s.q[i].y(), s.q[i].z()});
    }
  }
  VtpFile f;
  std::ostringstream x;
  x << "<Piece NumberOfPoints=\"" << points.size() / 3 << "\" NumberOfVerts=\"0\" "
    << "NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << offsets.size() << "\">\n";
  x << "<Points>\n";
  f.array(x, "Float64", "", 3, points);
  x << "</Points>\n<Polys>\n";
  f.array(x, "Int64", "connectivity", 1, conn);
  f.array(x, "Int64", "offsets", 1, offsets);
  x << "</Polys>\n<CellData Scalars=\"speed\" Vectors=\"velocity\">\n";
  f.array(x, "Int32", "id", 1, id);
  f.array(x, "Int32", "set", 1, set);
  f.array(x, "Int32", "kind", 1, kind);
  f.array(x, "Float64", "velocity", 3, vel);
  f.array(x, "Float64", "angular_velocity", 3, spin);
  f.array(x, "Float64", "speed", 1, speed);
  f.array(x, "Float64", "orientation", 4, orient);
  x << "</CellData>\n</Piece>\n";
  writeFileAtomic(path, f.finish(x.str(), timeComment("particles", s.time)));
}

void writeContactsVtp(const std::string& path, const State& s, const Model& m,
                      const std::vector<PairForce>& pairs) {
  std::vector<double> points, normal, tangential;
  std::vector<int64_t> conn, offsets;
  std::vector<int32_t> a, b;
  for (const PairForce& p : pairs) {
    if (m.bodies[p.a].mobility != Mobility::Dynamic || m.bodies[p.b].mobility != Mobility::Dynamic)
      continue;
    for (int i : {p.a, p.b}) {
      conn.push_back(static_cast<int64_t>(points.size() / 3));
      points.insert(points.end(), {s.x[i].x(), s.x[i].y(), s.x[i].z()});
    }
    offsets.push_back(static_cast<int64_t>(conn.size()));
    a.push_back(p.a);
    b.push_back(p.b);
    normal.push_back(p.normal);
    tangential.push_back(p.tangential);
  }
  VtpFile f;
  std::ostringstream x;
  x << "<Piece NumberOfPoints=\"" << points.size() / 3 << "\" NumberOfVerts=\"0\" "
    << "NumberOfLines=\"" << offsets.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  x << "<Points>\n";
  f.array(x, "Float64", "", 3, points);
  x << "</Points>\n<Lines>\n";
  f.array(x, "Int64", "connectivity", 1, conn);
  f.array(x, "Int64", "offsets", 1, offsets);
  x << "</Lines>\n<CellData Scalars=\"normal_force\">\n";
  f.array(x, "Int32", "a", 1, a);
  f.array(x, "Int32", "b", 1, b);
  f.array(x, "Float64", "normal_force", 1, normal);
  f.array(x, "Float64", "tangential_force", 1, tangential);
  x << "</CellData>\n</Piece>\n";
  writeFileAtomic(path, f.finish(x.str(), timeComment("contact network", s.time)));
}

void writePvd(const std::string& path, const std::vector<std::pair<double, std::string>>& files) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
  for (const auto& [t, file] : files)
    o << "<DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << file << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  writeFileAtomic(path, o.str());
}

}  // namespace facet
