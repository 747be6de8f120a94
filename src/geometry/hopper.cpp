#include "geometry/hopper.h"

#include <cmath>

namespace facet {
namespace {

using Vec2 = Eigen::Vector2d;

// A box wall whose inner face is the segment a -> b of the x-z plane, extended by ext_a and
// ext_b past its ends (to close corners); the particles are on the side of `inward`;
// `depth` is the half extent in y.
void addSlab(HopperWalls& w, const Vec2& a, const Vec2& b, const Vec2& inward, double thickness,
             double depth, double ext_a, double ext_b, const std::string& name) {
  const Vec2 u = (b - a).normalized();
  const Vec2 a2 = a - ext_a * u, b2 = b + ext_b * u;
  const Vec2 c = 0.5 * (a2 + b2) - 0.5 * thickness * inward.normalized();
  const Vec3 half(0.5 * (b2 - a2).norm(), depth, 0.5 * thickness);
  w.shapes.push_back(makeBox(half, name));
  // Box x along the segment, z across it: a rotation about y by minus the segment's angle.
  const Quat q(Eigen::AngleAxisd(-std::atan2(u.y(), u.x()), Vec3::UnitY()));
  w.pieces.push_back({static_cast<int>(w.shapes.size()) - 1, Vec3(c.x(), 0, c.y()), q});
}

// A wedge wall a -> b as addSlab, or, with the vibrator on it, in three pieces: a to the
// vibrator, the vibrator (its middle `mid` from a along the wall), the vibrator to b.
void addWedgeWall(HopperWalls& w, const Vec2& a, const Vec2& b, const Vec2& inward,
                  double thickness, double depth, double ext_a, double ext_b,
                  const std::string& name, bool vibrated, const Vibrator& vib, double mid,
                  bool a_is_top) {
  if (!vibrated) {
    addSlab(w, a, b, inward, thickness, depth, ext_a, ext_b, name);
    return;
  }
  const Vec2 u = (b - a).normalized();
  const Vec2 p = a + (mid - 0.5 * vib.length) * u, q = a + (mid + 0.5 * vib.length) * u;
  const std::string above = name + ", above the vibrator", below = name + ", below the vibrator";
  addSlab(w, a, p, inward, thickness, depth, ext_a, 0, a_is_top ? above : below);
  addSlab(w, p, q, inward, thickness, depth, 0, 0, "vibrator");
  w.vibrator = static_cast<int>(w.pieces.size()) - 1;
  w.vibrator_inward = Vec3(inward.x(), 0, inward.y());
  addSlab(w, q, b, inward, thickness, depth, 0, ext_b, a_is_top ? below : above);
}

}  // namespace

double SliceHopper::wedgeHeight() const {
  if (half_angle_deg >= 90) return 0;
  return 0.5 * (width - orifice) / std::tan(half_angle_deg * kPi / 180);
}

double SliceHopper::halfWidthAt(double z) const {
  const double zw = wedgeHeight();
  if (z >= zw || zw <= 0) return 0.5 * width;
  return 0.5 * orifice + (0.5 * width - 0.5 * orifice) * z / zw;
}

HopperWalls sliceHopperWalls(const SliceHopper& h, bool two_d) {
  HopperWalls w;
  const double depth = two_d ? 0.05 : 0.5 * h.gap + h.wall_thickness;
  const double zw = h.wedgeHeight(), hw = 0.5 * h.width, ho = 0.5 * h.orifice;
  const double t = h.wall_thickness;
  // Side walls from the wedge top to the top; the wedge from the orifice to the sides,
  // extended under the side walls but not into the orifice.
  addSlab(w, Vec2(hw, h.height), Vec2(hw, zw), Vec2(-1, 0), t, depth, 0, t, "side wall +x");
  addSlab(w, Vec2(-hw, zw), Vec2(-hw, h.height), Vec2(1, 0), t, depth, t, 0, "side wall -x");
  const Vec2 inR = zw > 0 ? Vec2(-zw, hw - ho).normalized() : Vec2(0, 1);  // +x wedge wall
  const Vec2 inL(-inR.x(), inR.y());
  const Vibrator& vib = h.vibrator;
  // Height per length along a wedge wall (no vibrator on a flat bottom: the reader refuses it).
  const double slant = vib.enabled ? std::cos(h.half_angle_deg * kPi / 180) : 1.0;
  // The +x wall from the top down, the -x wall from the orifice up (as they always were).
  addWedgeWall(w, Vec2(hw, zw), Vec2(ho, 0), inR, t, depth, t, 0, "hopper wall +x",
               vib.enabled && vib.side > 0, vib, (zw - vib.height) / slant, true);
  addWedgeWall(w, Vec2(-ho, 0), Vec2(-hw, zw), inL, t, depth, 0, t, "hopper wall -x",
               vib.enabled && vib.side < 0, vib, vib.height / slant, false);
  // The gate under the orifice, reaching under the wedge walls' ends.
  w.gate = static_cast<int>(w.pieces.size());
  addSlab(w, Vec2(-ho - t, 0), Vec2(ho + t, 0), Vec2(0, 1), t, depth, 0, 0, "gate");
  if (!two_d) {
    // Plane body frame: surface z = 0 with normal +z pointing at the particles.
    w.shapes.push_back(makePlane("plate"));
    const int plane = static_cast<int>(w.shapes.size()) - 1;
    w.pieces.push_back(
        {plane, Vec3(0, 0.5 * h.gap, 0), Quat::FromTwoVectors(Vec3::UnitZ(), -Vec3::UnitY())});
    w.pieces.push_back(
        {plane, Vec3(0, -0.5 * h.gap, 0), Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY())});
  }
  return w;
}

}  // namespace facet
