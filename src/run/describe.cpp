#include "run/describe.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "core/bodies.h"
#include "core/simulator.h"
#include "core/threads.h"
#include "io/text.h"
#include "run/fill.h"

namespace facet {
namespace {

// What the 60-degree dice studies found (scenes/studies/REPORT.md): through an orifice of
// about 6 particle diameters, polyhedra block in some seeds and not others, and flow rates
// spread widely between seeds, so one run decides nothing about a setting or an experiment.
std::string narrowOrificeWarning(const Scene& sc, const BuiltScene& b) {
  if (!sc.hopper.enabled || !sc.runs(StageKind::Discharge)) return "";
  const Model& m = b.model;
  double d = 0;  // the largest polyhedron's equivalent-volume diameter (m)
  std::string name;
  for (int i : b.particles) {
    const Shape& sh = m.shapes[m.bodies[i].shape];
    const double di = std::cbrt(6 * sh.volume / kPi);
    if (sh.type == ShapeType::Polyhedron && di > d) d = di, name = sc.particles[b.set_of[i]].name;
  }
  const double ratio = d > 0 ? sc.hopper.orifice / d : 1e300;
  if (ratio >= 8) return "";
  return "the orifice (" + fmt("%.3g", sc.hopper.orifice) + " m) is " + fmt("%.2g", ratio) +
         " equivalent diameters of the largest polyhedron ('" + name + "', " + fmt("%.3g", d) +
         " m). Through 12 cm (5.6 of the study's d20) facet's 322 dice blocked in 8 of 42 "
         "runs, their flow rates spread 29 % between packings, and a 1 % shorter time step "
         "alone moved one packing's flow rate by up to 17 % "
         "(scenes/studies/REPORT.md): compare settings or experiments over several seeds "
         "(scripts/study.py), not one run";
}

// Every stage that runs for a time must be longer than one step, or it runs none.
void checkStages(const Scene& sc, const BuiltScene& b) {
  const double ct = b.model.stability().contact_time;
  if (ct > 0.1) {
    const Model& m = b.model;
    int heavy = b.particles.front();
    for (int i : b.particles)
      if (m.bodies[i].mass > m.bodies[heavy].mass) heavy = i;
    throw SceneError(
        sc.path + ": the contact time is " + fmt("%.3g", ct) +
        " s (from the materials' stiffness and the particles' masses): particles would sink "
        "through each other under gravity. The study's kn = 5e4 N/m on 5 g dice gives about "
        "2 ms. Is a stiffness (kn, youngs) in the wrong unit, or a particle far too large (the "
        "heaviest, '" +
        sc.particles[b.set_of[heavy]].name + "', is " +
        fmt("%.3g", 2 * m.shapes[m.bodies[heavy].shape].bounding_radius) + " m across and " +
        fmt("%.3g", m.bodies[heavy].mass) +
        " kg; a mesh in millimetres needs unit_scale = 0.001)?");
  }
  const double dt = b.model.options.dt;
  auto need = [&](StageKind k, double t, const char* key) {
    if (!sc.runs(k) || t >= dt) return;
    throw SceneError(sc.path + ": " + key + " = " + fmt("%.4g", t) +
                     " s is shorter than one time step (dt = " + fmt("%.4g", dt) +
                     " s): the stage would run no step at all");
  };
  need(StageKind::Run, sc.run.duration, "[run] duration");
  need(StageKind::Settle, sc.settle.max_time, "[settle] max_time");
  need(StageKind::Discharge, sc.discharge.max_time, "[discharge] max_time");
  need(StageKind::Fill, sc.fill.max_time, "[fill] max_time");
}

// Particles placed, and the fill region, must be inside the container: the hopper's inside
// (above the gate, within the walls and the plates) and the particle side of plane walls.
void checkInside(const Scene& sc, const BuiltScene& b) {
  auto outside = [&](const Vec3& x, std::string* why) {
    if (sc.hopper.enabled) {
      const HopperSpec& h = sc.hopper;
      if (x.z() <= 0) return *why = "below the orifice (z <= 0, under the closed gate)", true;
      if (std::abs(x.x()) > h.halfWidthAt(x.z()))
        return *why = "outside the hopper's walls (|x| > " + fmt("%.4g", h.halfWidthAt(x.z())) +
                      " m at that height)",
               true;
      if (!sc.two_d && std::abs(x.y()) > 0.5 * h.gap)
        return *why = "outside the plates (|y| > " + fmt("%.4g", 0.5 * h.gap) + " m)", true;
    }
    for (const WallSpec& w : sc.walls)
      if (w.type == WallSpec::Plane && w.normal.normalized().dot(x - w.point) <= 0)
        return *why = "behind the plane wall '" + w.name + "'", true;
    return false;
  };
  std::string why;
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    const ParticleSet& p = sc.particles[s];
    for (size_t k = 0; k < p.positions.size(); ++k)
      if (outside(p.positions[k], &why))
        throw SceneError(sc.path + ": [[particles]] '" + p.name + "' position " +
                         std::to_string(k + 1) + " (" + fmt("%.4g", p.positions[k].x()) + ", " +
                         fmt("%.4g", p.positions[k].y()) + ", " + fmt("%.4g", p.positions[k].z()) +
                         ") m is " + why + ": particles must start inside the container");
  }
  if (!sc.runs(StageKind::Fill) || !sc.fill.region_given || sc.fill.whole_silo) return;
  const Region reg = fillRegion(sc, b);
  for (int c = 0; c < 8; ++c) {
    Vec3 x;
    for (int k = 0; k < 3; ++k) x[k] = (c >> k) & 1 ? reg.hi[k] : reg.lo[k];
    if (sc.two_d) x.y() = 0;
    // Above the hopper's top a particle falls in if it is within the width.
    if (sc.hopper.enabled && x.z() > sc.hopper.height) x.z() = sc.hopper.height;
    if (outside(x, &why))
      throw SceneError(sc.path + ": the [fill] region's corner (" + fmt("%.4g", x.x()) + ", " +
                       fmt("%.4g", x.y()) + ", " + fmt("%.4g", x.z()) + ") m is " + why +
                       ": the particles would be poured outside the container");
  }
}

// A particle of metres in a hopper of centimetres is most likely a mesh in millimetres
// read without unit_scale.
void checkSizes(const Scene& sc, BuiltScene& b) {
  const Model& m = b.model;
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    const Shape& sh = m.shapes[b.set_shape[s]];
    const double d = 2 * sh.bounding_radius;
    const ParticleSet& p = sc.particles[s];
    const double mass = sh.volume * m.materials[m.materialIndex(p.material)].density;  // (kg)
    const std::string unit =
        p.form == ParticleSet::Mesh ? " (a mesh file in millimetres needs unit_scale = 0.001)" : "";
    if (sc.hopper.enabled && d > sc.hopper.width)
      throw SceneError(sc.path + ": [[particles]] '" + p.name + "' is " + fmt("%.4g", d) +
                       " m across, wider than the hopper (" + fmt("%.4g", sc.hopper.width) + " m)" +
                       unit);
    if (d > 1)
      b.warnings.push_back("[[particles]] '" + p.name + "' is " + fmt("%.4g", d) +
                           " m across and " + fmt("%.4g", mass) + " kg: is that meant?" + unit);
    if (d < 1e-5)
      b.warnings.push_back("[[particles]] '" + p.name + "' is " + fmt("%.3g", d * 1e6) +
                           " micrometres across: is that meant? (lengths are in metres)");
  }
}

// Snapshots every step, or gigabytes of them, are a mistake more often than not.
void checkOutputVolume(const Scene& sc, BuiltScene& b) {
  const double every = sc.output.snapshot_interval;
  if (!(every > 0)) return;
  const double dt = b.model.options.dt;
  double longest = 0;  // the stages' time limits (s)
  if (sc.runs(StageKind::Fill)) longest += sc.fill.max_time;
  if (sc.runs(StageKind::Settle)) longest += sc.settle.max_time;
  if (sc.runs(StageKind::Open)) longest += sc.open.delay;
  if (sc.runs(StageKind::Discharge)) longest += sc.discharge.max_time;
  if (sc.runs(StageKind::Run)) longest += sc.run.duration;
  // About 250 bytes a body in the .facet file; in the particles' .vtp, 24 a vertex, 8 an
  // index and 108 a face (offset and cell data); in the contacts' about 3 lines a particle
  // of 80 bytes each.
  double bytes = 1000 + 250.0 * static_cast<double>(b.model.bodies.size());
  if (sc.output.vtk)
    for (int i : b.particles) {
      const Shape& s = b.model.shapes[b.model.bodies[i].shape];
      double v = 18, idx = 112, f = 32;  // a ball
      if (s.type == ShapeType::Polyhedron) {
        v = static_cast<double>(s.core.verts().size());
        f = static_cast<double>(s.core.faces().size());
        idx = 0;
        for (const PolyFace& face : s.core.faces()) idx += static_cast<double>(face.verts.size());
      }
      bytes += 24 * v + 8 * idx + 108 * f + 3 * 80;
    }
  const double total = longest / std::max(every, dt) * bytes;
  if (every < dt)
    b.warnings.push_back("[output] snapshot_interval = " + fmt("%.3g", every) +
                         " s is shorter than the time step (" + fmt("%.3g", dt) +
                         " s): a snapshot every step");
  if (total > 1e9 || every < dt)
    b.warnings.push_back("[output] snapshot_interval = " + fmt("%.3g", every) + " s may write " +
                         fmt("%.0f", longest / std::max(every, dt)) + " snapshots, about " +
                         fmt("%.3g", total / 1e9) + " GB, if the stages run to their limits");
}

}  // namespace

std::string describeScene(const Scene& sc, const BuiltScene& b) {
  const Model& m = b.model;
  std::ostringstream o;
  o << "scene: " << sc.name << " (" << sc.path << "), " << (sc.two_d ? "2D" : "3D") << ", seed "
    << sc.seed << "\n";
  for (const std::string& s : sc.overrides) o << "  --set " << s << "\n";
  o << "particles: " << b.particles.size() << " in " << sc.particles.size()
    << " set(s), total mass " << fmt("%.5g", b.total_mass) << " kg\n";
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    const ParticleSet& p = sc.particles[s];
    const Shape& sh = m.shapes[b.set_shape[s]];
    const double mass = sh.volume * m.materials[m.materialIndex(p.material)].density;  // (kg)
    o << "  " << std::left << std::setw(10) << p.name << std::right << std::setw(5) << p.count
      << "  ";
    if (isRound(sh.type))
      o << (sh.type == ShapeType::Disc ? "disc" : "sphere")
        << " d = " << fmt("%.4g", 2 * sh.sweep_radius) << " m";
    else
      o << (sh.sweep_radius > 0 ? "rounded" : "sharp") << " polyhedron, " << sh.core.verts().size()
        << " vertices, " << sh.core.faces().size() << " faces"
        << (sh.sweep_radius > 0 ? ", r = " + fmt("%.3g", sh.sweep_radius) + " m" : "");
    o << ", " << fmt("%.4g", sh.volume) << " m^3, " << fmt("%.4g", mass) << " kg each, "
      << p.material << "\n";
  }
  if (sc.hopper.enabled) {
    const HopperSpec& h = sc.hopper;
    o << "hopper: width " << h.width << " m, height " << h.height << " m, half-angle "
      << h.half_angle_deg << " deg (wedge " << fmt("%.4g", h.wedgeHeight()) << " m high), orifice "
      << h.orifice << " m" << (sc.two_d ? "" : ", plate gap " + fmt("%.4g", h.gap) + " m")
      << ", walls " << h.wall_thickness << " m thick, " << h.material << "\n";
    if (h.vibrator.enabled) {
      const Vibrator& v = h.vibrator;
      const double w = 2 * kPi * v.frequency;
      o << "vibrator: on the " << (v.side > 0 ? "+x" : "-x") << " wall, " << fmt("%.4g", v.length)
        << " m long, its middle " << fmt("%.4g", v.height) << " m above the orifice; from the "
        << "opening its face moves in by A (1 - cos 2 pi f t), A = " << fmt("%.4g", v.amplitude)
        << " m, f = " << fmt("%.4g", v.frequency) << " Hz (peak acceleration "
        << fmt("%.3g", v.amplitude * w * w) << " m/s^2)\n";
    }
  }
  if (!sc.walls.empty()) {
    o << "walls: " << sc.walls.size() << " more ([[wall]])\n";
    for (const WallSpec& w : sc.walls) {
      int triangles = 0;  // a mesh's wall pieces: thin shapes under its name
      for (const Body& body : m.bodies)
        triangles += m.shapes[body.shape].thin && m.shapes[body.shape].name == w.name;
      o << "  " << w.name << ": "
        << (w.type == WallSpec::Plane ? "plane"
            : w.type == WallSpec::Box ? "box"
                                      : "mesh " + w.file + ", " + std::to_string(triangles) +
                                            " triangles, unit_scale " + fmt("%.6g", w.unit_scale))
        << ", " << w.material << (w.gate ? ", the gate" : "") << "\n";
    }
  }
  const StabilityInfo& st = m.stability();
  o << "time step: " << fmt("%.3g", m.options.dt) << " s"
    << (sc.dt_auto ? " (auto: contact time / " + fmt("%.0f", sc.steps_per_contact) +
                         ", at most half the critical step)"
                   : "")
    << "; critical " << fmt("%.3g", st.dt_critical) << " s, contact time "
    << fmt("%.3g", st.contact_time) << " s, " << fmt("%.0f", st.steps_per_contact)
    << " steps per contact\n";
  if (!st.limiting.empty()) o << "  limited by " << st.limiting << "\n";
  if (std::any_of(sc.materials.begin(), sc.materials.end(),
                  [](const Material& x) { return x.youngs > 0; }))
    o << "  Hertz-Mindlin's contact time and stiffness at the fastest impact expected, "
      << fmt("%.3g", b.impact_speed) << " m/s (" << b.impact_from << ")\n";
  o << "method: patch law " << (m.options.patch_law == PatchLaw::Area ? "area" : "point")
    << ", sharp polyhedra by "
    << (m.options.sharp_law == SharpLaw::Volume ? "the overlap volume's energy" : "points")
    << ", friction "
    << (m.options.friction_mode == FrictionMode::PerPair          ? "per pair"
        : m.options.friction_mode == FrictionMode::PerPairDeepest ? "per pair at the deepest point"
                                                                  : "per point")
    << (m.options.manifold == ManifoldMethod::Exhaustive
            ? ", manifold exhaustive (the first implementation)"
        : m.options.manifold == ManifoldMethod::Validate
            ? ", manifold validated against full enumeration every step"
            : "")
    << "; " << resolveThreads(m.options.threads) << " thread(s)"
    << (m.options.threads == 0 ? " (every core, or OMP_NUM_THREADS)" : "")
    << (m.options.thread_tuning && resolveThreads(m.options.threads) > 1
            ? ", or one where timing finds one faster (scene.thread_tuning)"
            : "")
    << "\nstages:";
  auto stageStep = [&](double steps_per_contact) {
    if (!(steps_per_contact > 0)) return std::string();
    const double dt = m.autoTimeStep(steps_per_contact);
    return ", dt " + fmt("%.3g", dt) + " s: " + fmt("%.0f", st.contact_time / dt) +
           " steps per contact";
  };
  for (StageKind s : sc.stages) {
    o << " " << stageName(s);
    if (s == StageKind::Fill) {
      const Region reg = fillRegion(sc, b);
      o << " (" << sc.fill.rate << " particles/s into x " << fmt("%.3g", reg.lo.x()) << ".."
        << fmt("%.3g", reg.hi.x()) << ", z " << fmt("%.3g", reg.lo.z()) << ".."
        << fmt("%.3g", reg.hi.z()) << " m" << stageStep(sc.fill.steps_per_contact) << ")";
    }
    if (s == StageKind::Settle)
      o << " (to " << sc.settle.ke_per_particle << " J per particle, at most " << sc.settle.max_time
        << " s" << stageStep(sc.settle.steps_per_contact) << ")";
    if (s == StageKind::Open)
      o << " (after " << sc.open.delay << " s"
        << (sc.open.slide ? std::string(", the gate sliding out along ") +
                                (sc.open.direction.x() > 0 ? "+x" : "+y") + " at " +
                                fmt("%.3g", sc.open.speed) + " m/s"
                          : std::string(", the gate removed at once"))
        << ")";
    if (s == StageKind::Discharge)
      o << " (at most " << sc.discharge.max_time << " s, blocked after "
        << sc.discharge.blocked_after
        << " s without a particle out, out below z = " << fmt("%.3g", b.exit_z) << " m)";
    if (s == StageKind::Run) o << " (" << sc.run.duration << " s)";
  }
  o << "\n";
  for (const std::string& w : st.warnings) o << "warning: " << w << "\n";
  const std::string narrow = narrowOrificeWarning(sc, b);
  if (!narrow.empty()) o << "warning: " << narrow << "\n";
  for (const std::string& n : b.notes) o << "note: " << n << "\n";
  for (const std::string& w : b.warnings) o << "warning: " << w << "\n";
  return o.str();
}

void checkFit(const Scene& sc, BuiltScene& b) {
  const Model& m = b.model;
  const bool fills = sc.runs(StageKind::Fill);
  const Region reg = fillRegion(sc, b);
  if (fills && sc.hopper.enabled)
    for (int k = 0; k < 3; ++k)
      if (reg.hi[k] < reg.lo[k])
        throw SceneError(sc.path +
                         ": particles cannot fit in the fill region: the default region "
                         "above the silo is empty (the particles are too large for the hopper)");
  std::mt19937_64 rng(12345);
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    const Shape& sh = m.shapes[b.set_shape[s]];
    if (!sc.hopper.enabled || sc.two_d) continue;
    double thinnest = 1e300;
    for (int t = 0; t < 4000 && thinnest >= sc.hopper.gap; ++t) {
      const Quat q = randomOrientation(rng, false);
      thinnest = std::min(thinnest,
                          extentAlong(sh, q, Vec3::UnitY()) + extentAlong(sh, q, -Vec3::UnitY()));
    }
    if (thinnest >= sc.hopper.gap)
      throw SceneError(
          sc.path + ": particles '" + sc.particles[s].name +
          "' cannot fit between the plates: [hopper] gap = " + fmt("%.4g", sc.hopper.gap) +
          " m, and no orientation tried is thinner than " + fmt("%.4g", thinnest) + " m");
  }
  checkStages(sc, b);
  checkInside(sc, b);
  checkSizes(sc, b);
  checkOutputVolume(sc, b);
  Simulator sim(m);
  for (int i : b.particles) {
    const ParticleSet& p = sc.particles[b.set_of[i]];
    if (p.positions.empty())
      sim.deactivate(i);
    else
      sim.activate(i, m.bodies[i].x0, m.bodies[i].q0);
  }
  const std::string deep = deepOverlaps(sim, b, kPlacedOverlapFraction);
  if (!deep.empty())
    throw SceneError(sc.path + ": " + deep + "; place them apart (positions, rotation, tilt)");
}

std::string deepOverlaps(Simulator& sim, const BuiltScene& b, double fraction) {
  try {
    sim.detect();
  } catch (const BlowUpError& e) {
    // Cores that intersect (two particles at one point): the contact layer refuses them.
    std::string what = e.what();
    const size_t from = what.find("): "), to = what.find("; the time step");
    if (from != std::string::npos)
      what = what.substr(from + 3, to == std::string::npos ? to : to - from - 3);
    return "particles overlap at the start so deeply that the contact layer cannot resolve "
           "them (two placed at one point?): " +
           what;
  }
  const Model& m = sim.model();
  auto name = [&](int i) {
    return (b.set_of[i] >= 0 ? "particle " : "wall ") + std::to_string(i) + " ('" +
           m.shapes[m.bodies[i].shape].name + "')";
  };
  std::ostringstream o;
  int n = 0;
  for (const ContactPair& p : sim.contactPairs()) {
    const ContactPoint* pts = &sim.contactPoints()[p.first];
    const double depth = pts[deepestPoint(pts, p.count)].depth;
    double size = 1e300;
    for (int i : {p.a, p.b})
      if (m.bodies[i].mobility == Mobility::Dynamic) size = std::min(size, m.bodySize(i));
    if (!(depth > fraction * size)) continue;
    if (n++ < 5)
      o << (n > 1 ? "; " : ": ") << name(p.a) << " and " << name(p.b) << " by "
        << fmt("%.3g", depth * 1e3) << " mm (" << fmt("%.2g", 100 * depth / size)
        << " % of the smaller particle's size)";
  }
  if (n == 0) return "";
  return std::to_string(n) + " pair(s) overlap at the start by more than " +
         fmt("%.0f", 100 * fraction) + " % of the smaller particle's size" + o.str() +
         (n > 5 ? "; and " + std::to_string(n - 5) + " more" : "");
}

}  // namespace facet
