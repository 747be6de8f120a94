// What the dice study measured of a packing and a flow besides the discharge curve (seeds.md,
// study 1): the static packing before opening (its free surface, and how the dice lie) and the
// flow pattern during discharge (core flow or mass flow).
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/types.h"

namespace facet {

class Simulator;
struct Scene;
struct BuiltScene;
struct SliceHopper;

// Where a point lies against a slice hopper's bottom walls (the wedge walls, or the floor
// beside the orifice when the bottom is flat): its distance from the nearer one's inner face
// (m, positive inside), how far along that wall from the orifice's edge (m) and the wall's
// length (m); `beside` when |x| is beyond the orifice's half-length (over a wall, not the hole).
struct BottomWallCoords {
  double dist = 0, along = 0, wall_len = 0;
  bool beside = false;
  // Within `band` (m) of the wall's face and over its length.
  bool near(double band) const { return beside && dist < band && along >= 0 && along <= wall_len; }
};
BottomWallCoords bottomWallCoords(const SliceHopper& hopper, const Vec3& x);

// The mean equivalent-sphere diameter of the particles (m).
double meanEquivalentDiameter(const BuiltScene& built);

// The pile-up on the bottom walls (seeds.md study 5: dice pile up there more than spheres):
// the mass at rest inside the hopper (above the orifice plane, speed under 5 % of sqrt(g d),
// d a particle's bounding diameter, the discharge clock's threshold), all of it and the part
// in the layer on the bottom walls (centres within 1.5 mean equivalent diameters of a bottom
// wall's face, as for the flow pattern). The layer is NaN without a slice hopper.
struct RestingMass {
  double total = 0, wall_layer = 0;  // (kg)
};
RestingMass restingMass(const Scene& scene, const BuiltScene& built, double mean_diameter,
                        const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                        const std::function<bool(int)>& active);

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
