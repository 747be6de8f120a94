#include "run/describe.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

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
    int body = -1;
    for (int i : b.particles)
      if (b.set_of[i] == static_cast<int>(s)) body = i;
    const Shape& sh = m.shapes[m.bodies[body].shape];
    o << "  " << std::left << std::setw(10) << p.name << std::right << std::setw(5) << p.count
      << "  ";
    if (isRound(sh.type))
      o << (sh.type == ShapeType::Disc ? "disc" : "sphere")
        << " d = " << fmt("%.4g", 2 * sh.sweep_radius) << " m";
    else
      o << (sh.sweep_radius > 0 ? "rounded" : "sharp") << " polyhedron, " << sh.core.verts().size()
        << " vertices, " << sh.core.faces().size() << " faces"
        << (sh.sweep_radius > 0 ? ", r = " + fmt("%.3g", sh.sweep_radius) + " m" : "");
    o << ", " << fmt("%.4g", sh.volume) << " m^3, " << fmt("%.4g", m.bodies[body].mass)
      << " kg each, " << p.material << "\n";
  }
  if (sc.hopper.enabled) {
    const HopperSpec& h = sc.hopper;
    o << "hopper: width " << h.width << " m, height " << h.height << " m, half-angle "
      << h.half_angle_deg << " deg (wedge " << fmt("%.4g", h.wedgeHeight()) << " m high), orifice "
      << h.orifice << " m" << (sc.two_d ? "" : ", plate gap " + fmt("%.4g", h.gap) + " m")
      << ", walls " << h.wall_thickness << " m thick, " << h.material << "\n";
  }
  if (!sc.walls.empty()) o << "walls: " << sc.walls.size() << " more ([[wall]])\n";
  const StabilityInfo& st = m.stability();
  o << "time step: " << fmt("%.3g", m.options.dt) << " s"
    << (sc.dt_auto ? " (auto: contact time / " + fmt("%.0f", sc.steps_per_contact) +
                         ", at most half the critical step)"
                   : "")
    << "; critical " << fmt("%.3g", st.dt_critical) << " s, contact time "
    << fmt("%.3g", st.contact_time) << " s, " << fmt("%.0f", st.steps_per_contact)
    << " steps per contact\n";
  if (!st.limiting.empty()) o << "  limited by " << st.limiting << "\n";
  o << "method: patch law " << (m.options.patch_law == PatchLaw::Area ? "area" : "point")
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
    << (m.options.threads == 0 ? " (every core, or OMP_NUM_THREADS)" : "") << "\nstages:";
  for (StageKind s : sc.stages) {
    o << " " << stageName(s);
    if (s == StageKind::Fill) {
      const Region reg = fillRegion(sc, b);
      o << " (" << sc.fill.rate << " particles/s into x " << fmt("%.3g", reg.lo.x()) << ".."
        << fmt("%.3g", reg.hi.x()) << ", z " << fmt("%.3g", reg.lo.z()) << ".."
        << fmt("%.3g", reg.hi.z()) << " m)";
    }
    if (s == StageKind::Settle)
      o << " (to " << sc.settle.ke_per_particle << " J per particle, at most " << sc.settle.max_time
        << " s)";
    if (s == StageKind::Open) o << " (after " << sc.open.delay << " s)";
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
  return o.str();
}

void checkFit(const Scene& sc, const BuiltScene& b) {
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
  double volume = 0;
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    int body = -1;
    for (int i : b.particles)
      if (b.set_of[i] == static_cast<int>(s)) body = i;
    const Shape& sh = m.shapes[m.bodies[body].shape];
    volume += sh.volume * sc.particles[s].count;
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
  if (sc.hopper.enabled) {
    const HopperSpec& h = sc.hopper;
    const double zw = h.wedgeHeight();
    const double area = 0.5 * (h.width + h.orifice) * zw + h.width * (h.height - zw);  // (m^2)
    const double silo = area * (sc.two_d ? 1.0 : h.gap);
    const double packed = sc.two_d ? 0 : volume / 0.6;  // random packing near 60 % solid
    if (!sc.two_d && packed > silo)
      throw SceneError(sc.path + ": particles cannot fit in the silo: " + fmt("%.4g", volume) +
                       " m^3 of particles need about " + fmt("%.4g", packed) +
                       " m^3 at 60 % packing, the silo holds " + fmt("%.4g", silo) + " m^3");
  }
}

}  // namespace facet
