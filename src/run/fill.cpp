#include "run/fill.h"

#include <algorithm>
#include <cmath>

#include "core/simulator.h"

namespace facet {
namespace {

// No overlap with any wall: planes by the rotated shape's support, boxes (conservatively)
// by the bounding sphere against the box's face planes.
bool fitsWalls(const Simulator& sim, const Shape& s, const Quat& q, const Vec3& x) {
  const Model& m = sim.model();
  for (size_t w = 0; w < m.bodies.size(); ++w) {
    const Body& wb = m.bodies[w];
    if (wb.mobility == Mobility::Dynamic || !sim.active(static_cast<int>(w))) continue;
    const Shape& ws = m.shapes[wb.shape];
    const Vec3& c = sim.state().x[w];
    const Quat& wq = sim.state().q[w];
    if (ws.type == ShapeType::Plane) {
      const Vec3 n = wq * Vec3::UnitZ();
      if (n.dot(x - c) - extentAlong(s, q, -n) < 1e-4) return false;
    } else if (ws.type == ShapeType::Polyhedron) {
      const Vec3 local = wq.conjugate() * (x - c);
      double dist = -1e300;
      for (const PolyFace& f : ws.core.faces())
        dist = std::max(dist, f.normal.dot(local) - f.offset);
      if (dist - ws.sweep_radius < s.bounding_radius + 1e-4) return false;
    }
  }
  return true;
}

}  // namespace

Quat randomOrientation(std::mt19937_64& rng, bool two_d) {
  if (two_d) {
    std::uniform_real_distribution<double> a(0, 2 * kPi);
    return Quat(Eigen::AngleAxisd(a(rng), Vec3::UnitY()));
  }
  std::normal_distribution<double> g(0, 1);
  return Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
}

Region fillRegion(const Scene& sc, const BuiltScene& b) {
  if (sc.fill.region_given) return {sc.fill.lo, sc.fill.hi};
  double R = 0;
  for (int i : b.particles)
    R = std::max(R, b.model.shapes[b.model.bodies[i].shape].bounding_radius);
  const HopperSpec& h = sc.hopper;
  const double top = h.height - R - 1e-3, zw = h.wedgeHeight();
  const double hy = sc.two_d ? 0 : 0.5 * h.gap;
  if (sc.fill.whole_silo)  // the box around the inside; tryInsert keeps within the walls
    return {Vec3(-0.5 * h.width + R + 1e-3, -hy, R + 1e-3),
            Vec3(0.5 * h.width - R - 1e-3, hy, top)};
  const double lo = std::max(zw + R, h.height - 0.25 * (h.height - zw));
  const double hx = 0.5 * h.width - R - 1e-3;
  return {Vec3(-hx, -hy, std::min(lo, top)), Vec3(hx, hy, top)};
}

bool tryInsert(Simulator& sim, const Scene& sc, const BuiltScene& b, int body, const Region& reg,
               std::mt19937_64& rng) {
  const Model& m = b.model;
  const Shape& s = m.shapes[m.bodies[body].shape];
  std::uniform_real_distribution<double> u(0, 1);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const Quat q = randomOrientation(rng, sc.two_d);
    Vec3 x;
    for (int k = 0; k < 3; ++k) x[k] = reg.lo[k] + (reg.hi[k] - reg.lo[k]) * u(rng);
    if (sc.two_d) x.y() = 0;
    if (sc.fill.whole_silo && std::abs(x.x()) >= sc.hopper.halfWidthAt(x.z())) continue;
    if (!fitsWalls(sim, s, q, x)) continue;
    bool free = true;
    for (int j : b.particles) {
      if (!sim.active(j)) continue;
      const double rr = s.bounding_radius + m.shapes[m.bodies[j].shape].bounding_radius;
      if ((sim.state().x[j] - x).squaredNorm() < rr * rr) {
        free = false;
        break;
      }
    }
    if (!free) continue;
    const ParticleSet& p = sc.particles[b.set_of[body]];
    sim.activate(body, x, q, p.velocity + sc.fill.speed * Vec3(0, 0, -1), p.spin);
    return true;
  }
  return false;
}

}  // namespace facet
