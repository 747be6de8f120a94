// Pouring particles in (the fill stage): the region they enter, random orientations, and a
// placement that overlaps no particle or wall.
#pragma once
#include <random>

#include "scene/scene.h"

namespace facet {

class Simulator;

struct Region {
  Vec3 lo, hi;  // (m)
};
// The scene's [fill] region, or by default the top quarter of the silo.
Region fillRegion(const Scene& scene, const BuiltScene& built);
// Uniform over rotations (3D), or about y (2D).
Quat randomOrientation(std::mt19937_64& rng, bool two_d);
// Up to 20 random poses of `body` in `region`; the first that overlaps no active particle
// (bounding spheres) and no wall puts it into the simulation. False if none fit.
bool tryInsert(Simulator& sim, const Scene& scene, const BuiltScene& built, int body,
               const Region& region, std::mt19937_64& rng);

}  // namespace facet
