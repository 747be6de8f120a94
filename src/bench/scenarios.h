// Built-in scenes for `facet bench heap|spheres` and the tests (scene files are in scenes/):
// the seed study's dice and sphere materials and a box or slice to hold them.
#pragma once
#include <cstdint>

#include "core/model.h"
#include "geometry/dice.h"

namespace facet {

class Simulator;

// Seed materials (seeds.md, study 1) as the validation scenes give them
// (scenes/slice_hopper_60_{dice,spheres}.toml: kn = kt = 5e4 N/m, mu = 0.28; dice e = 0.54,
// spheres e = 0.59, rolling friction 0.0005 particle-particle, 0.019 particle-wall).
Material seedDiceMaterial(DieKind kind);
Material seedSphereMaterial();
Material seedWallMaterial(bool for_spheres);

// Adds the rounded die of `kind` (0.1 cm edge radius, the study's volume) as a shape.
int addSeedDieShape(Model& m, DieKind kind, double rounding = kSeedEdgeRadius);

// Walls as planes: a floor at z = 0 and vertical walls at x = +-hx and y = +-hy (m).
void addPlaneBox(Model& m, int material, double hx, double hy);

// 322 mixed rounded dice (the study's counts) on a grid above a 20 x 20 cm box, random
// orientations from `seed`. Returns the first particle index.
int buildDiceHeap(Model& m, uint64_t seed);
// 322 spheres of radius 1 cm in the 45 x 2.5 cm slice (study 1's comparison set); the
// seed argument is unused (all spheres are alike) and kept for a uniform signature.
int buildSphereSlice(Model& m, uint64_t seed);
// Places the particles of buildDiceHeap / buildSphereSlice (grid + random orientation).
void placeOnGrid(Simulator& sim, int first, double hx, double hy, double spacing, double z0,
                 uint64_t seed);

}  // namespace facet
