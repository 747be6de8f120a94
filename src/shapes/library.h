// Particle shapes as a user asks for them: a mesh file or a library die, rounded or sharp,
// sized by a scale factor, a volume, an edge length or an equivalent-sphere diameter; and the
// shape library in shapes/ (the seed dice and the 2D study's polygons), generated from exact
// geometry.
#pragma once
#include <string>
#include <vector>

#include "geometry/polyhedron.h"
#include "shapes/mesh_io.h"

namespace facet {

enum class SizeBy {
  AsIs,                // the file's size (after the unit scale)
  Scale,               // value = factor applied to the whole particle
  Volume,              // value = particle volume (m^3)
  EdgeLength,          // value = longest edge of the sharp solid (m); volume follows from it
  EquivalentDiameter,  // value = diameter of the sphere of equal volume (m)
};

struct SizeSpec {
  SizeBy by = SizeBy::AsIs;
  double value = 1;
};

// A particle's geometry: the core polyhedron and the rounding radius it is swept by.
struct ParticleForm {
  ConvexPolyhedron core;  // centred on the centroid of the core (m)
  double rounding = 0;    // (m); 0 = sharp
};

// Sizes a particle. `form` is either the particle's outer sharp solid (form_is_core false:
// a rounded particle then gets a shrunk core so that it keeps the sized solid's volume, as a
// real die whose edges are worn round does) or the core of a rounded shape (a facet core
// file: sizing scales the core at a fixed rounding radius until the volume is right).
// Throws std::invalid_argument for a size that is not positive or a rounding too large.
ParticleForm sizeParticle(const ConvexPolyhedron& form, double rounding, bool form_is_core,
                          const SizeSpec& size);

// Where a particle's shape comes from.
struct ShapeSource {
  std::string file;       // mesh file (OBJ, STL, PLY, OFF, ...)
  double unit_scale = 1;  // file units to metres (0.001 for millimetre files)
  double rounding = -1;   // rounding radius (m); < 0: the file's own (0 unless a core file)
  SizeSpec size;
};

// A particle as loaded: its sized form, and the file as read (vertex counts, volumes of the
// mesh and its hull after the unit scale, warnings).
struct LoadedParticle {
  ParticleForm form;
  MeshShape mesh;
};

// Loads and sizes. Errors (MeshError, std::invalid_argument) name the file.
LoadedParticle loadParticle(const ShapeSource& src);

double longestEdge(const ConvexPolyhedron& p);   // (m)
double shortestEdge(const ConvexPolyhedron& p);  // (m)

// The regular n-gon (3 <= n <= 8 in the library) as a prism: corners on a circle of radius
// `circumradius` in the x-z plane (the plane of facet's 2D mode), extruded +-thickness/2 in y.
ConvexPolyhedron polygonPrism(int n, double circumradius, double thickness);

// One file of the shape library.
struct LibraryShape {
  std::string file;  // e.g. "d10_rounded.obj"
  std::string description;
  ParticleForm form;         // the core the file holds, and the rounding it declares
  double target_volume = 0;  // the study's volume (m^3); 0 when the study gives none
};
std::vector<LibraryShape> shapeLibrary();

// Writes every library shape into `dir` as OBJ, and dir/README.md with the table of what the
// shapes are, their volumes against the study's and the d10's derived dimensions.
void writeShapeLibrary(const std::string& dir);

}  // namespace facet
