#include "run/packing.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/simulator.h"
#include "scene/scene.h"

namespace facet {
namespace {

double equivalentDiameter(const Shape& s) {
  return std::cbrt(6 * s.volume / kPi);
}

}  // namespace

PackingStats measurePacking(const Scene& sc, const BuiltScene& b, const Simulator& sim) {
  PackingStats out;
  const Model& m = b.model;
  const State& st = sim.state();
  double d = 0;
  for (int i : b.particles) d = std::max(d, equivalentDiameter(m.shapes[m.bodies[i].shape]));
  const double half = 0.5 * sc.hopper.width;
  const int columns = d > 0 ? std::max(1, static_cast<int>(std::floor(2 * half / d))) : 1;
  const double w = 2 * half / columns;
  std::vector<double> top(columns, -1e300);
  const double cos_flat = std::cos(PackingStats::kFlatDeg * kPi / 180);
  std::map<int, PackingStats::SetOrientation> by_set;
  for (int i : b.particles) {
    if (!sim.active(i)) continue;
    const Shape& s = m.shapes[m.bodies[i].shape];
    const Vec3& x = st.x[i];
    const int c = std::clamp(static_cast<int>(std::floor((x.x() + half) / w)), 0, columns - 1);
    top[c] = std::max(top[c], x.z() + s.bounding_radius);
    if (s.type != ShapeType::Polyhedron) continue;
    PackingStats::SetOrientation& o = by_set[b.set_of[i]];
    ++o.particles;
    double down = -1, plates = -1;
    for (const PolyFace& f : s.core.faces()) {
      const Vec3 n = st.q[i] * f.normal;
      down = std::max(down, -n.z());
      plates = std::max(plates, std::abs(n.y()));
    }
    o.flat += down >= cos_flat;
    o.facing_plates += plates >= cos_flat;
  }
  for (int c = 0; c < columns; ++c)
    if (top[c] > -1e300) out.free_surface.emplace_back(-half + (c + 0.5) * w, top[c]);
  for (auto& [set, o] : by_set) {
    o.set = sc.particles[set].name;
    out.orientation.push_back(o);
  }
  return out;
}

BottomWallCoords bottomWallCoords(const SliceHopper& h, const Vec3& x) {
  const double a = h.half_angle_deg * kPi / 180;
  const double B = 0.5 * h.orifice;
  const double ax = std::abs(x.x());
  BottomWallCoords c;
  // The wedge wall's inner face is the line from the orifice's edge at the half-angle from
  // the vertical (a flat bottom: the floor beside the orifice).
  c.dist = -(ax - B) * std::cos(a) + x.z() * std::sin(a);
  c.along = (ax - B) * std::sin(a) + x.z() * std::cos(a);
  c.wall_len = h.half_angle_deg >= 90 ? 0.5 * h.width - B : h.wedgeHeight() / std::cos(a);
  c.beside = ax > B;
  return c;
}

double meanEquivalentDiameter(const BuiltScene& b) {
  double d = 0;
  for (int i : b.particles) d += equivalentDiameter(b.model.shapes[b.model.bodies[i].shape]);
  return b.particles.empty() ? 0 : d / static_cast<double>(b.particles.size());
}

RestingMass restingMass(const Scene& sc, const BuiltScene& b, double d_mean,
                        const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                        const std::function<bool(int)>& active) {
  RestingMass out;
  const Model& m = b.model;
  const double g = m.options.gravity.norm();
  if (!sc.hopper.enabled) out.wall_layer = std::nan("");
  for (int i : b.particles) {
    if (!active(i) || x[i].z() < 0) continue;
    const double d = 2 * m.shapes[m.bodies[i].shape].bounding_radius;
    if (v[i].norm() >= 0.05 * std::sqrt(g * d)) continue;
    out.total += m.bodies[i].mass;
    if (sc.hopper.enabled && bottomWallCoords(sc.hopper, x[i]).near(1.5 * d_mean))
      out.wall_layer += m.bodies[i].mass;
  }
  return out;
}

FlowPattern measureFlowPattern(const Scene& sc, const BuiltScene& b, const Simulator& sim) {
  FlowPattern f;
  const State& st = sim.state();
  if (b.particles.empty()) return f;
  const double d = meanEquivalentDiameter(b);
  const SliceHopper& h = sc.hopper;
  const double z_top = h.half_angle_deg >= 90 ? 3 * d : h.wedgeHeight();
  double wall = 0, centre = 0;
  for (int i : b.particles) {
    if (!sim.active(i)) continue;
    const Vec3& x = st.x[i];
    if (x.z() < 0 || x.z() > z_top) continue;
    const double speed = st.v[i].norm();
    if (std::abs(x.x()) < 1.5 * d) {
      centre += speed;
      ++f.centre_particles;
    }
    if (bottomWallCoords(h, x).near(1.5 * d)) {
      wall += speed;
      ++f.wall_particles;
    }
  }
  f.measured = f.wall_particles > 0 && f.centre_particles > 0;
  f.wall_speed = f.wall_particles ? wall / f.wall_particles : 0;
  f.centre_speed = f.centre_particles ? centre / f.centre_particles : 0;
  return f;
}

}  // namespace facet
