// What the dice study measured of a packing and a flow besides the discharge curve (seeds.md,
// study 1): the static packing before opening (its free surface, and how the dice lie) and the
// flow pattern during discharge (core flow or mass flow).
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace facet {

class Simulator;
struct Scene;
struct BuiltScene;

struct PackingStats {
  // The free surface: per column of the silo (columns as wide as the largest particle's
  // equivalent diameter, across the width), the column's centre x and the highest particle
  // top (centre z + bounding radius) in it (m); columns with no particle are left out.
  std::vector<std::pair<double, double>> free_surface;
  // How the polyhedra lie, per particle set: "flat" when the face turned most nearly down has
  // its outward normal within kFlatDeg of straight down (resting on a face), "facing the
  // plates" when a face's normal is within kFlatDeg of the plates' normal (+-y: a face seen
  // whole through the glass).
  struct SetOrientation {
    std::string set;
    int particles = 0, flat = 0, facing_plates = 0;
  };
  std::vector<SetOrientation> orientation;
  static constexpr double kFlatDeg = 10;
};

// The packing of the active particles in a slice-hopper scene.
PackingStats measurePacking(const Scene& scene, const BuiltScene& built, const Simulator& sim);

// The flow pattern: the mean speed of the particles near the hopper's bottom walls (centres
// within 1.5 mean equivalent diameters of a wedge wall's inner face, beside the orifice)
// against that of the particles near the centre line (|x| under 1.5 diameters) in the same
// height range (z from 0 to the wedge's top, or to 3 diameters over a flat bottom). Mass flow
// moves both (a ratio of order one); core flow leaves the walls still (a ratio near zero).
struct FlowPattern {
  bool measured = false;
  double time_since_open = 0;  // when it was taken (s)
  double fraction = 0;         // of the mass discharged then
  double wall_speed = 0;       // mean speed of the wall band (m/s)
  double centre_speed = 0;     // of the centre band (m/s)
  int wall_particles = 0, centre_particles = 0;
  double ratio() const { return centre_speed > 0 ? wall_speed / centre_speed : 0; }
};

FlowPattern measureFlowPattern(const Scene& scene, const BuiltScene& built, const Simulator& sim);

}  // namespace facet
