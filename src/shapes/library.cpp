#include "shapes/library.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "geometry/dice.h"
#include "geometry/mass_properties.h"
#include "io/files.h"
#include "shapes/mesh_io.h"

namespace facet {
namespace {

double volumeOf(const ConvexPolyhedron& p) {
  return polyhedronMoments(p).volume;
}

std::string num(double x) {
  std::ostringstream o;
  o << std::setprecision(6) << x;
  return o.str();
}

// Scale s of `c` at which the core swept by r has volume V (Steiner's volume grows with s).
double coreScaleForVolume(const ConvexPolyhedron& c, double r, double V) {
  const double sphere = 4.0 / 3.0 * kPi * r * r * r;
  if (!(V > sphere))
    throw std::invalid_argument("rounding radius " + num(r) + " m is too large for volume " +
                                num(V) + " m^3 (the rounding sphere alone has " + num(sphere) +
                                " m^3)");
  double lo = 0, hi = std::cbrt(V / volumeOf(c));
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (steinerVolume(c.scaled(mid), r) < V ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double longestEdge(const ConvexPolyhedron& p) {
  double l = 0;
  for (const PolyEdge& e : p.edges()) l = std::max(l, (p.verts()[e.a] - p.verts()[e.b]).norm());
  return l;
}

double shortestEdge(const ConvexPolyhedron& p) {
  double l = 1e300;
  for (const PolyEdge& e : p.edges()) l = std::min(l, (p.verts()[e.a] - p.verts()[e.b]).norm());
  return l;
}

ParticleForm sizeParticle(const ConvexPolyhedron& form, double r, bool form_is_core,
                          const SizeSpec& size) {
  if (!(r >= 0) || !std::isfinite(r))
    throw std::invalid_argument("rounding radius must be >= 0 m, got " + num(r));
  if (size.by != SizeBy::AsIs && (!(size.value > 0) || !std::isfinite(size.value)))
    throw std::invalid_argument("size must be > 0, got " + num(size.value));
  const MassProperties mp = massFromMoments(polyhedronMoments(form));
  const ConvexPolyhedron c = form.transformed(Mat3::Identity(), -mp.com);
  const double V0 = mp.volume;
  if (form_is_core && size.by == SizeBy::AsIs) return {c, r};
  if (size.by == SizeBy::Scale && (form_is_core || r == 0))
    return {c.scaled(size.value), form_is_core ? r * size.value : 0.0};

  double V = V0;  // the particle's volume (m^3)
  switch (size.by) {
    case SizeBy::AsIs:
      break;
    case SizeBy::Scale:
      V = std::pow(size.value, 3) * V0;
      break;
    case SizeBy::Volume:
      V = size.value;
      break;
    case SizeBy::EdgeLength:
      V = V0 * std::pow(size.value / longestEdge(c), 3);
      break;
    case SizeBy::EquivalentDiameter:
      V = kPi / 6 * std::pow(size.value, 3);
      break;
  }
  if (r == 0) return {c.scaled(std::cbrt(V / V0)), 0.0};
  return {c.scaled(coreScaleForVolume(c, r, V)), r};
}

LoadedParticle loadParticle(const ShapeSource& src) {
  MeshShape m = loadMeshShape(src.file, src.unit_scale);
  double r = src.rounding >= 0 ? src.rounding : m.rounding_radius;
  if (m.declares_core && src.rounding >= 0 && std::abs(src.rounding - m.rounding_radius) > 1e-12)
    throw std::invalid_argument(
        src.file + ": the file is the core of a rounded shape with rounding radius " +
        num(m.rounding_radius) + " m; give no rounding radius, or use the sharp file, not " +
        num(src.rounding) + " m");
  LoadedParticle out;
  try {
    out.form = sizeParticle(m.hull, r, m.declares_core, src.size);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(src.file + ": " + e.what());
  }
  out.mesh = std::move(m);
  return out;
}

ConvexPolyhedron polygonPrism(int n, double R, double t) {
  if (n < 3) throw std::invalid_argument("a polygon needs at least 3 corners");
  std::vector<Vec3> p;
  for (int k = 0; k < n; ++k) {
    // Lowest edge horizontal: the polygon rests on a side.
    const double a = -kPi / 2 + kPi / n + 2 * kPi * k / n;
    for (double y : {-t / 2, t / 2}) p.push_back({R * std::cos(a), y, R * std::sin(a)});
  }
  return ConvexPolyhedron::fromPoints(p);
}

std::vector<LibraryShape> shapeLibrary() {
  std::vector<LibraryShape> lib;
  const char* names[] = {"tetrahedron", "cube", "octahedron", "pentagonal trapezohedron",
                         "icosahedron"};
  for (const DieSpec& d : seedDice()) {
    const std::string what = names[static_cast<int>(d.kind)];
    lib.push_back({std::string(d.name) + ".obj",
                   what + " (" + d.name + "), sharp",
                   {sharpDie(d.kind, d.volume), 0.0},
                   d.volume});
    lib.push_back({std::string(d.name) + "_rounded.obj",
                   what + " (" + d.name + "), core of the die rounded by " +
                       num(kSeedEdgeRadius * 1e3) + " mm",
                   {roundedDieCore(d.kind, d.volume, kSeedEdgeRadius), kSeedEdgeRadius},
                   d.volume});
  }
  const char* poly[] = {"",         "",        "",         "triangle", "square",
                        "pentagon", "hexagon", "heptagon", "octagon"};
  for (int n = 3; n <= 8; ++n)
    lib.push_back({"polygon" + std::to_string(n) + ".obj",
                   std::string("regular ") + poly[n] +
                       " prism, circumradius 5 mm, thickness 5 mm (x-z plane, for 2D)",
                   {polygonPrism(n, 0.005, 0.005), 0.0},
                   0.0});
  return lib;
}

void writeShapeLibrary(const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::ostringstream md;
  md << "# The shape library\n\n"
        "Generated by `facet shapes --out shapes` from exact geometry "
        "(src/shapes/library.cpp, src/geometry/dice.cpp); do not edit by hand. Units: metres. "
        "The dice are sized to the volumes of the slice-hopper study (seeds.md, study 1: "
        "Powder Technology 214 (2011) 431-442). A `_rounded` file is the core of the rounded "
        "die: the die is that core swept by a sphere of the rounding radius, which the file "
        "declares in its header, and it keeps the sharp die's volume (the core is shrunk; the "
        "d10 keeps its 2.21 cm apex-to-apex height). Spheres and discs are analytic shapes, "
        "not files.\n\n"
        "| file | shape | vertices | faces | rounding (mm) | volume (cm3) | study (cm3) | "
        "difference | longest edge (cm) |\n|---|---|---|---|---|---|---|---|---|\n";
  md << std::fixed;
  for (const LibraryShape& s : shapeLibrary()) {
    const double V =
        s.form.rounding > 0 ? steinerVolume(s.form.core, s.form.rounding) : volumeOf(s.form.core);
    std::vector<std::string> header = {"facet shape library: " + s.description,
                                       "generated by `facet shapes` from exact geometry; metres",
                                       "volume " + num(V) + " m^3"};
    writeObj(dir + "/" + s.file, s.form.core, header, s.form.rounding);
    md << "| " << s.file << " | " << s.description << " | " << s.form.core.verts().size() << " | "
       << s.form.core.faces().size() << " | " << std::setprecision(1) << s.form.rounding * 1e3
       << " | " << std::setprecision(3) << V * 1e6 << " | ";
    if (s.target_volume > 0) {
      // Rounded to the digits shown, so that a difference of -1e-14 % prints as 0.000 %.
      const double pct = std::round(1e5 * (V / s.target_volume - 1)) / 1e3;
      md << s.target_volume * 1e6 << " | " << std::setprecision(3) << (pct == 0 ? 0.0 : pct)
         << " %";
    } else
      md << "- | -";
    md << " | " << std::setprecision(3) << longestEdge(s.form.core) * 100 << " |\n";
  }
  // The d10: what the apex height and the volume make of the lengths the study's figure marks.
  const ConvexPolyhedron d10 = sharpDie(DieKind::D10, seedDie(DieKind::D10).volume);
  const auto& v = d10.verts();
  double across = 0;
  for (const PolyFace& f : d10.faces()) across = std::max(across, 2 * f.offset);
  Vec3 apex = v[0];
  for (const Vec3& p : v)
    if (p.z() > apex.z()) apex = p;
  double ring = 0, longDiagonal = 1e300;  // the kite's long diagonal: apex to its far corner
  for (const Vec3& p : v) {
    if (std::abs(p.z()) > 0.9 * apex.z()) continue;  // the two apexes
    ring = std::hypot(p.x(), p.y());
    if (p.z() < 0) longDiagonal = std::min(longDiagonal, (p - apex).norm());
  }
  md << std::setprecision(3) << "\nThe sharp d10 (apex to apex " << kSeedD10ApexHeight * 100
     << " cm, volume " << volumeOf(d10) * 1e6 << " cm3): kite edges " << longestEdge(d10) * 100
     << " cm (apex to ring) and " << shortestEdge(d10) * 100 << " cm (ring to ring), ring "
     << "diameter " << 2 * ring * 100 << " cm, short kite diagonal "
     << 2 * ring * std::sin(kPi / 5) * 100 << " cm, long kite diagonal " << longDiagonal * 100
     << " cm, thickness across opposite faces " << across * 100
     << " cm. The study's figure marks 1.67 cm and 1.32 cm without naming them: they are, "
     << "within 1 %, the long and short diagonals of the kite face.\n\n"
     << "The study's edge lengths (cm): d4 2.08, d6 1.56, d8 1.76, d20 1.32. The rounded "
        "files' longest edge is the core's.\n";
  writeFileAtomic(dir + "/README.md", md.str());
}

}  // namespace facet
