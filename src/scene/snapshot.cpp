#include "scene/snapshot.h"

#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/world.h"

namespace facet {

void writeSnapshot(const std::string& path, const Simulator& sim, const SnapshotInfo& info) {
  const State& s = sim.state();
  std::ostringstream o;
  o << std::setprecision(17);
  o << "facet-snapshot 1\n";
  o << "scene " << info.scene << "\n";
  o << "stage_done " << (info.stage_done.empty() ? "-" : info.stage_done) << "\n";
  o << "open_time " << info.open_time << "\n";
  o << "discharged " << info.discharged << " " << info.discharged_mass << "\n";
  o << "time " << s.time << " step " << s.step << "\n";
  o << "bodies " << s.x.size() << "\n";
  o << "# index active x y z (m) qw qx qy qz vx vy vz (m/s) Lx Ly Lz (kg m^2/s) fx fy fz (N) "
       "tx ty tz (N m)\n";
  for (size_t i = 0; i < s.x.size(); ++i) {
    o << i << " " << int(s.active[i]) << " " << s.x[i].x() << " " << s.x[i].y() << " " << s.x[i].z()
      << " " << s.q[i].w() << " " << s.q[i].x() << " " << s.q[i].y() << " " << s.q[i].z() << " "
      << s.v[i].x() << " " << s.v[i].y() << " " << s.v[i].z() << " " << s.L[i].x() << " "
      << s.L[i].y() << " " << s.L[i].z() << " " << s.f[i].x() << " " << s.f[i].y() << " "
      << s.f[i].z() << " " << s.tau[i].x() << " " << s.tau[i].y() << " " << s.tau[i].z() << "\n";
  }
  o << "springs " << s.history.size() << "\n";
  o << "# key tangential (m) rolling (rad) last_step\n";
  for (const auto& [key, h] : s.history)
    o << key << " " << h.tangential.x() << " " << h.tangential.y() << " " << h.tangential.z() << " "
      << h.rolling.x() << " " << h.rolling.y() << " " << h.rolling.z() << " " << h.last_step
      << "\n";
  o << "end\n";
  writeFileAtomic(path, o.str());
}

State readSnapshot(const std::string& path, std::size_t bodies, SnapshotInfo& info) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the snapshot");
  int line = 0;
  std::string text;
  auto next = [&]() -> std::istringstream {
    while (std::getline(in, text)) {
      ++line;
      if (!text.empty() && text[0] != '#') return std::istringstream(text);
    }
    throw std::runtime_error(path + ": the snapshot ends early (line " + std::to_string(line) +
                             ")");
  };
  auto bad = [&](const std::string& what) {
    return std::runtime_error(path + ":" + std::to_string(line) + ": " + what + ": '" + text + "'");
  };
  std::string word;
  int version = 0;
  if (!(next() >> word >> version) || word != "facet-snapshot" || version != 1)
    throw bad("not a facet snapshot (expected 'facet-snapshot 1')");
  {
    auto l = next();
    l >> word;
    std::getline(l >> std::ws, info.scene);
    if (word != "scene") throw bad("expected 'scene NAME'");
  }
  if (!(next() >> word >> info.stage_done) || word != "stage_done")
    throw bad("expected 'stage_done'");
  if (info.stage_done == "-") info.stage_done.clear();
  if (!(next() >> word >> info.open_time) || word != "open_time") throw bad("expected 'open_time'");
  if (!(next() >> word >> info.discharged >> info.discharged_mass) || word != "discharged")
    throw bad("expected 'discharged N MASS'");
  State s;
  std::string w2;
  if (!(next() >> word >> s.time >> w2 >> s.step) || word != "time")
    throw bad("expected 'time T step N'");
  std::size_t n = 0;
  if (!(next() >> word >> n) || word != "bodies") throw bad("expected 'bodies N'");
  if (n != bodies)
    throw std::runtime_error(path + ": the snapshot has " + std::to_string(n) +
                             " bodies, this scene " + std::to_string(bodies) +
                             " (a snapshot of another scene?)");
  s.x.resize(n);
  s.q.resize(n);
  s.v.resize(n);
  s.L.resize(n);
  s.w.assign(n, Vec3::Zero());
  s.f.resize(n);
  s.tau.resize(n);
  s.active.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto l = next();
    std::size_t idx;
    int act;
    double qw, qx, qy, qz;
    if (!(l >> idx >> act >> s.x[i].x() >> s.x[i].y() >> s.x[i].z() >> qw >> qx >> qy >> qz >>
          s.v[i].x() >> s.v[i].y() >> s.v[i].z() >> s.L[i].x() >> s.L[i].y() >> s.L[i].z() >>
          s.f[i].x() >> s.f[i].y() >> s.f[i].z() >> s.tau[i].x() >> s.tau[i].y() >> s.tau[i].z()) ||
        idx != i)
      throw bad("expected body " + std::to_string(i) +
                ": index active x y z qw qx qy qz v L f tau");
    s.q[i] = Quat(qw, qx, qy, qz);
    s.active[i] = act != 0;
  }
  std::size_t k = 0;
  if (!(next() >> word >> k) || word != "springs") throw bad("expected 'springs N'");
  for (std::size_t j = 0; j < k; ++j) {
    auto l = next();
    uint64_t key;
    SpringHistory h;
    if (!(l >> key >> h.tangential.x() >> h.tangential.y() >> h.tangential.z() >> h.rolling.x() >>
          h.rolling.y() >> h.rolling.z() >> h.last_step))
      throw bad("expected a spring: key t t t r r r last_step");
    s.history[key] = h;
  }
  if (!(next() >> word) || word != "end") throw bad("expected 'end'");
  return s;
}

void writeVtk(const std::string& path, const Simulator& sim, const std::vector<int>& set_of) {
  const Model& m = sim.model();
  const State& s = sim.state();
  std::ostringstream pts, polys, cellBody, cellSet, cellSpeed;
  int npts = 0, ncells = 0, nidx = 0;
  pts << std::setprecision(9);
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    const Body& b = m.bodies[i];
    if (b.kind != BodyKind::Dynamic || !s.active[i]) continue;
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
      verts.push_back({0, 0, sh.radius});
      for (int a = 1; a < nl; ++a)
        for (int c = 0; c < nm; ++c) {
          const double th = kPi * a / nl, ph = 2 * kPi * c / nm;
          verts.push_back(sh.radius * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                           std::cos(th)));
        }
      verts.push_back({0, 0, -sh.radius});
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
