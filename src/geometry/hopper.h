// The slice hopper of seeds.md study 1 as wall geometry: vertical side walls `width` apart,
// a wedge below them at `half_angle` from the vertical (90 = flat bottom) down to an orifice
// of length `orifice` at z = 0, a gate under the orifice, and (3D) two plates `gap` apart.
// Every wall is a sharp box `wall_thickness` thick whose inner face is the rig's surface.
// Units: m, angles in degrees.
#pragma once
#include <string>
#include <vector>

#include "geometry/shape.h"

namespace facet {

// A point-source vibrator: a stretch of one inclined hopper wall, cut out of it, that moves
// along the wall's inward normal once the gate opens (the scene's [hopper.vibrator]). Its face
// starts flush with the wall and goes in and out again: displacement A (1 - cos 2 pi f t),
// between 0 and a stroke of 2 A, never behind the wall.
struct Vibrator {
  bool enabled = false;
  int side = +1;         // the wall at +x (+1) or -x (-1)
  double height = 0;     // of its middle above the orifice plane (m)
  double length = 0.02;  // along the wall (m)
  double amplitude = 0;  // A (m)
  double frequency = 0;  // f (Hz)
};

struct SliceHopper {
  double width = 0.45, height = 0.60, gap = 0.025, half_angle_deg = 60, orifice = 0.12;  // (m)
  double wall_thickness = 0.01;                                                          // (m)
  Vibrator vibrator;
  double wedgeHeight() const;  // z at which the wedge meets the side walls (m)
  // The inside's half width at height z above the orifice (m): the wedge's below
  // wedgeHeight(), the side walls' above.
  double halfWidthAt(double z) const;
};

// The walls' shapes and poses, in the order they become bodies: the side walls, the wedge
// walls (the vibrator's wall in three pieces: below it, the vibrator, above it), the gate,
// then (3D) the two plates, which share one plane shape.
struct HopperWalls {
  struct Piece {
    int shape = 0;  // index into shapes
    Vec3 x = Vec3::Zero();
    Quat q = Quat::Identity();
  };
  std::vector<Shape> shapes;
  std::vector<Piece> pieces;
  int gate = -1;                        // index into pieces
  int vibrator = -1;                    // index into pieces, -1 if none
  Vec3 vibrator_inward = Vec3::Zero();  // its face's unit normal, into the hopper
};
// `two_d`: no plates, and walls deep enough in y for the 2D mode.
HopperWalls sliceHopperWalls(const SliceHopper& hopper, bool two_d);

}  // namespace facet
