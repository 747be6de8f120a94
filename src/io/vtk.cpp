#include "io/vtk.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "io/files.h"

namespace facet {

void writeVtk(const std::string& path, const Model& m, const State& s,
              const std::vector<int>& set_of) {
  std::ostringstream pts, polys, cellBody, cellSet, cellSpeed;
  int npts = 0, ncells = 0, nidx = 0;
  pts << std::setprecision(9);
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    const Body& b = m.bodies[i];
    if (b.mobility != Mobility::Dynamic || !s.active[i]) continue;
    const Shape& sh = m.shapes[b.shape];
    const Mat3 R = s.q[i].toRotationMatrix();
    std::vector<Vec3> verts;
    std::vector<std::vector<int>> faces;
    if (sh.type == ShapeType::Polyhedron) {
      verts = sh.core.verts();
      for (const PolyFace& f : sh.core.faces()) faces.push_back(f.verts);
    } else {
      // A sphere (or disc) as an octahedron-subdivided ball: 18 vertices, 32 triangles.
      const int nl = 4, nm = 8;
      verts.push_back({0, 0, sh.sweep_radius});
      for (int a = 1; a < nl; ++a)
        for (int c = 0; c < nm; ++c) {
          const double th = kPi * a / nl, ph = 2 * kPi * c / nm;
          verts.push_back(sh.sweep_radius * Vec3(std::sin(th) * std::cos(ph),
                                                 std::sin(th) * std::sin(ph), std::cos(th)));
        }
      verts.push_back({0, 0, -sh.sweep_radius});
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
    for (const Vec3& v : verts) {
      const Vec3 x = s.x[i] + R * v;
      pts << x.x() << " " << x.y() << " " << x.z() << "\n";
    }
    for (const auto& f : faces) {
      polys << f.size();
      for (int v : f) polys << " " << npts + v;
      polys << "\n";
      cellBody << i << "\n";
      cellSet << (i < set_of.size() ? set_of[i] : -1) << "\n";
      cellSpeed << s.v[i].norm() << "\n";
      ++ncells;
      nidx += 1 + static_cast<int>(f.size());
    }
    npts += static_cast<int>(verts.size());
  }
  std::ostringstream o;
  o << "# vtk DataFile Version 3.0\nfacet particles at t = " << s.time
    << " s (m, m/s)\nASCII\nDATASET POLYDATA\n";
  o << "POINTS " << npts << " double\n" << pts.str();
  o << "POLYGONS " << ncells << " " << nidx << "\n" << polys.str();
  o << "CELL_DATA " << ncells << "\n";
  o << "SCALARS body int 1\nLOOKUP_TABLE default\n" << cellBody.str();
  o << "SCALARS set int 1\nLOOKUP_TABLE default\n" << cellSet.str();
  o << "SCALARS speed double 1\nLOOKUP_TABLE default\n" << cellSpeed.str();
  writeFileAtomic(path, o.str());
}

}  // namespace facet
