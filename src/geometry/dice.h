// The five dice of the slice-hopper study (seeds.md, study 1: Powder Technology 214 (2011)
// 431-442), built from exact geometry and sized to the study's volumes.
#pragma once
#include <array>
#include <string>

#include "geometry/polyhedron.h"

namespace facet {

enum class DieKind { D4, D6, D8, D10, D20 };

struct DieSpec {
  DieKind kind;
  const char* name;  // "d4", ...
  int count;         // dice of this kind in the 322-dice mix
  double volume;     // (m^3), from the study's table
  double density;    // (kg/m^3), from the study's table
};

// The study's table: d10 90 x 2.73 cm3 at 1.65 g/cm3, d8 31 x 2.57 at 1.56, d4 29 x 1.05 at
// 2.19, d20 81 x 5.02 at 1.27, d6 91 x 3.83 at 1.17.
const std::array<DieSpec, 5>& seedDice();
const DieSpec& seedDie(DieKind kind);
constexpr double kSeedD10ApexHeight = 0.0221;  // apex to apex of the study's d10 (m)
constexpr double kSeedEdgeRadius = 0.001;      // edge and vertex rounding of the dice (m)

// A sharp die of the given volume (m^3), centred on its centroid. The d10 is the
// pentagonal trapezohedron whose apex-to-apex height is kSeedD10ApexHeight.
ConvexPolyhedron sharpDie(DieKind kind, double volume);

// The core of a rounded die: core swept by a sphere of `radius` has the given volume. The
// core is the sharp die shrunk (faces moved in), not the die grown, so the rounded die keeps
// the real die's volume; the d10 keeps its apex height (core apex height + 2 radius).
ConvexPolyhedron roundedDieCore(DieKind kind, double volume, double radius);

// Pentagonal trapezohedron with apexes at z = +-half_height and ring radius rho (m).
ConvexPolyhedron trapezohedron(double half_height, double rho);

}  // namespace facet
