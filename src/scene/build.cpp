// buildScene: a scene's model, with the slice hopper's walls and gate and the
// bookkeeping the stages need (see scene.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>

#include "io/text.h"
#include "scene/scene.h"
#include "shapes/mesh_io.h"

namespace facet {
namespace {

// The fastest impact the scene expects: a particle's start speed (a set's velocity, the
// fill's speed) plus the fall from where it starts (the fill region's top, or its position)
// to the lowest floor (the hopper's gate at z = 0, a [[wall]] gate, or an upward-facing plane
// wall),
// sqrt(v0^2 + 2 g H); at least 1 m/s, the speed the time step assumed before.
void expectImpacts(const Scene& sc, BuiltScene& out) {
  const Vec3 gvec = out.model.options.gravity;
  const double g = gvec.norm();
  const Vec3 up = g > 0 ? Vec3(-gvec / g) : Vec3::UnitZ();
  double floor = 1e300;
  if (sc.hopper.enabled) floor = 0;
  for (const WallSpec& w : sc.walls)
    if (w.gate) floor = std::min(floor, 0.0);  // a gate's top is the orifice plane z = 0
  for (const WallSpec& w : sc.walls)
    if (w.type == WallSpec::Plane && w.normal.normalized().dot(up) > 0.7)
      floor = std::min(floor, w.point.dot(up));
  double best = 0;
  std::string from;
  auto consider = [&](double v0, double height, const std::string& what) {
    const double fall = floor < 1e299 ? std::max(0.0, height - floor) : 0.0;
    const double v = std::sqrt(v0 * v0 + 2 * g * fall);
    if (v > best) {
      best = v;
      std::ostringstream s;
      s << what << ": " << fmt("%.3g", v0) << " m/s and a fall of " << fmt("%.3g", fall) << " m";
      from = s.str();
    }
  };
  for (const ParticleSet& p : sc.particles) {
    for (const Vec3& x : p.positions)
      consider(p.velocity.norm(), x.dot(up), "particles '" + p.name + "' as placed");
    if (p.positions.empty() && sc.runs(StageKind::Fill)) {
      const double top = sc.fill.region_given ? sc.fill.hi.dot(up)
                         : sc.hopper.enabled  ? sc.hopper.height
                                              : 0.0;
      consider(p.velocity.norm() + sc.fill.speed, top, "particles '" + p.name + "' poured");
    }
  }
  out.impact_speed = std::max(1.0, best);
  out.impact_from = best >= 1.0 ? from : "at least 1 m/s (" + from + ")";
}

// The orifice's gate (the [hopper]'s, or a [[wall]] with gate = true): a sliding gate is
// kinematic, still until the open stage starts it (runner.cpp sets t_start and t_end).
void makeGate(const Scene& sc, int body, BuiltScene& out) {
  out.gate = body;
  if (!sc.open.slide) return;
  Body& g = out.model.bodies[body];
  g.mobility = Mobility::Kinematic;
  g.motion.type = Motion::Linear;
  g.motion.velocity = sc.open.speed * sc.open.direction;
  g.motion.t_start = g.motion.t_end = 1e300;
}

}  // namespace

void buildScene(const Scene& sc, BuiltScene& out) {
  Model& m = out.model;
  m = Model{};
  m.options = sc.options;
  for (const Material& mat : sc.materials) m.addMaterial(mat);
  m.pair_overrides = sc.pairs;
  std::mt19937_64 rng(sc.seed);

  // Particles: one shape per set, bodies in a random pouring order.
  std::vector<std::pair<int, int>> order;  // (set, shape)
  double maxBound = 0;
  double volume = 0;        // of all the particles (m^3)
  std::vector<int> shapes;  // model shape of each set
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    const ParticleSet& p = sc.particles[s];
    Shape shape;
    if (p.form == ParticleSet::Sphere) {
      shape = makeSphere(p.diameter / 2, p.name);
    } else if (p.form == ParticleSet::Disc) {
      shape = makeDisc(p.diameter / 2, p.thickness, p.name);
    } else {
      LoadedParticle lp;
      try {
        lp = loadParticle(p.source);
      } catch (const std::exception& e) {
        throw SceneError(sc.path + ": [[particles]] '" + p.name + "': " + e.what());
      }
      for (const std::string& w : lp.mesh.warnings) out.notes.push_back(p.source.file + ": " + w);
      shape = makePolyhedron(lp.form.core, lp.form.rounding, p.name);
    }
    maxBound = std::max(maxBound, shape.bounding_radius);
    volume += shape.volume * p.count;
    shapes.push_back(m.addShape(shape));
  }
  // Refuse what cannot fit before a body is allocated (a count of millions would take
  // gigabytes first).
  if (sc.hopper.enabled && !sc.two_d) {
    const HopperSpec& h = sc.hopper;
    const double zw = h.wedgeHeight();
    const double area = 0.5 * (h.width + h.orifice) * zw + h.width * (h.height - zw);  // (m^2)
    const double silo = area * h.gap;
    const double packed = volume / 0.6;  // random packing near 60 % solid
    if (packed > silo)
      throw SceneError(sc.path + ": particles cannot fit in the silo: " + fmt("%.4g", volume) +
                       " m^3 of particles need about " + fmt("%.4g", packed) +
                       " m^3 at 60 % packing, the silo holds " + fmt("%.4g", silo) + " m^3");
  }
  for (size_t s = 0; s < sc.particles.size(); ++s)
    for (int k = 0; k < sc.particles[s].count; ++k)
      order.emplace_back(static_cast<int>(s), shapes[s]);
  std::vector<int> fixedFirst, poured;
  for (size_t k = 0; k < order.size(); ++k)
    (sc.particles[order[k].first].positions.empty() ? poured : fixedFirst)
        .push_back(static_cast<int>(k));
  if (sc.fill.random_order) std::shuffle(poured.begin(), poured.end(), rng);
  std::vector<int> setCounter(sc.particles.size(), 0);
  std::vector<std::pair<int, int>> sequence;
  for (int k : fixedFirst) sequence.push_back(order[k]);
  for (int k : poured) sequence.push_back(order[k]);
  for (const auto& [s, shape] : sequence) {
    const ParticleSet& p = sc.particles[s];
    const int body = m.addParticle(shape, m.materialIndex(p.material));
    out.particles.push_back(body);
    if (!p.positions.empty()) {
      m.bodies[body].x0 = p.positions[setCounter[s]];
      // rotation and tilt turn the shape as its file draws it (the input frame), not its
      // principal axes, which are arbitrary where two moments are equal (a d10's).
      const Quat turn = p.rotation_deg != 0
                            ? Quat(Eigen::AngleAxisd(p.rotation_deg * kPi / 180, p.rotation_axis))
                            : Quat(Eigen::AngleAxisd(p.tilt_deg * kPi / 180, Vec3::UnitY()));
      m.bodies[body].q0 = (turn * Quat(m.shapes[shape].input_axes)).normalized();
    }
    ++setCounter[s];
    out.total_mass += m.bodies[body].mass;
  }

  // Walls.
  if (sc.hopper.enabled) {
    const int mat = m.materialIndex(sc.hopper.material);
    const HopperWalls walls = sliceHopperWalls(sc.hopper, sc.two_d);
    std::vector<int> shape;  // model index of each of the walls' shapes
    for (const Shape& s : walls.shapes) shape.push_back(m.addShape(s));
    for (size_t k = 0; k < walls.pieces.size(); ++k) {
      const HopperWalls::Piece& p = walls.pieces[k];
      const int body = m.addWall(shape[p.shape], mat, p.x, p.q);
      if (static_cast<int>(k) == walls.gate) makeGate(sc, body, out);
      if (static_cast<int>(k) == walls.vibrator) {
        // Still until the open stage starts it (runner.cpp sets t_start); then
        // A (1 - cos 2 pi f t) along the inward normal: a sine of phase -90 degrees.
        const Vibrator& v = sc.hopper.vibrator;
        Body& b = m.bodies[body];
        b.mobility = Mobility::Kinematic;
        b.motion.type = Motion::Sine;
        b.motion.axis = walls.vibrator_inward;
        b.motion.amplitude = v.amplitude;
        b.motion.frequency = v.frequency;
        b.motion.phase = -0.5 * kPi;
        b.motion.t_start = 1e300;
        out.vibrator = body;
      }
    }
  }
  for (const WallSpec& w : sc.walls) {
    const int mat = m.materialIndex(w.material);
    const Quat q(Eigen::AngleAxisd(w.angle_deg * kPi / 180, w.axis));
    const Mobility mobility =
        w.motion.type == Motion::None ? Mobility::Static : Mobility::Kinematic;
    auto add = [&](int shape, const Vec3& x, const Quat& r) {
      const int b = m.addWall(shape, mat, x, r, w.motion);
      m.bodies[b].mobility = mobility;
      return b;
    };
    if (w.type == WallSpec::Plane) {
      const int b = add(m.addShape(makePlane(w.name)), w.point,
                        Quat::FromTwoVectors(Vec3::UnitZ(), w.normal));
      if (w.gate) {
        if (w.normal.z() < 1 - 1e-9 || std::abs(w.point.z()) > 1e-9)
          throw SceneError(sc.path + ": [[wall]] '" + w.name +
                           "' (gate = true): a gate plane is the orifice plane z = 0 facing up "
                           "(point [x, y, 0], normal [0, 0, 1]); it has point z = " +
                           fmt("%.6g", w.point.z()) +
                           " m, normal z = " + fmt("%.6g", w.normal.z()));
        makeGate(sc, b, out);
      }
    } else if (w.type == WallSpec::Box) {
      const int b = add(m.addShape(makeBox(w.half_extents, w.name)), w.point, q);
      if (w.gate) {
        const double top = w.point.z() + extentAlong(m.shapes[m.bodies[b].shape], q, Vec3::UnitZ());
        if (std::abs(top) > 1e-9)
          throw SceneError(sc.path + ": [[wall]] '" + w.name +
                           "' (gate = true): a gate's top is the orifice plane z = 0; this box's "
                           "top is at z = " +
                           fmt("%.6g", top) + " m");
        makeGate(sc, b, out);
      }
    } else {
      TriangleMesh tm;
      try {
        tm = readTriangleMesh(w.file, w.unit_scale, nullptr, false);
      } catch (const std::exception& e) {
        throw SceneError(sc.path + ": [[wall]] '" + w.name + "': " + e.what());
      }
      // Each triangle is a thin wall piece (both sides solid): any wall shape, convex or not.
      // The mesh's topology lets a sphere on a shared edge or vertex touch it once.
      std::vector<int> bodies;
      std::vector<std::array<int, 3>> tris;
      for (const auto& tri : tm.tris) {
        const Vec3 a = tm.verts[tri[0]], b = tm.verts[tri[1]], c = tm.verts[tri[2]];
        const Vec3 g = (a + b + c) / 3;
        const int shape = m.addShape(makeTriangle(a, b, c, w.name));
        const std::vector<Vec3>& core = m.shapes[shape].core.verts();
        if (core.size() != 3 || (core[0] - (a - g)).norm() > 1e-12 * (1 + a.norm()) ||
            (core[1] - (b - g)).norm() > 1e-12 * (1 + b.norm()))
          throw SceneError(sc.path + ": [[wall]] '" + w.name +
                           "': a triangle's corners were reordered (internal error)");
        bodies.push_back(add(shape, w.point + q * g, q));
        tris.push_back({tri[0], tri[1], tri[2]});
      }
      m.addMeshTopology(bodies, tris);
    }
  }
  if (out.gate >= 0) out.exit_z = -sc.discharge.exit_depth - maxBound;
  out.set_shape = shapes;
  out.set_of.assign(m.bodies.size(), -1);
  for (size_t k = 0; k < out.particles.size(); ++k)
    out.set_of[out.particles[k]] = sequence[k].first;

  // The time step.
  expectImpacts(sc, out);
  try {
    m.options.dt = sc.dt;
    m.options.auto_dt_steps_per_contact = sc.dt_auto ? sc.steps_per_contact : 0;
    m.finalize(out.impact_speed);
  } catch (const ModelError& e) {
    const std::string what = e.what();
    if (!sc.dt_auto && what.find("time step") != std::string::npos)
      throw SceneError(sc.dt_where + ": " + what);
    throw SceneError(sc.path + ": " + what);
  }
}

}  // namespace facet
