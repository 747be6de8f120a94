// Twisting friction of a contact patch (issue 14): one tangential spring at the centre of
// pressure resists sliding but not spin about the normal, so a die spinning on a face never
// stopped. A patch gets an angular spring about its normal, of its own:
//
//   stiffness  k_tw = kt <r^2>            (N m/rad): the tangential stiffness kt spread
//                                         evenly over the patch (a uniform foundation),
//   Coulomb    |M| <= mu F_n <r>          (N m): every element of a uniformly pressed patch
//                                         sliding at the friction limit about the centre,
//   dashpot    c_tw = 2 zeta sqrt(k_tw I*) (N m s/rad) while it sticks, none while it slides,
//
// with <r> and <r^2> the mean distance and mean squared distance of the patch from its
// centre of pressure (the centre of the normal forces, blended with the patch law's), zeta the
// pair's damping
// ratio and I* the pair's effective moment of inertia about the normal. The spring angle
// (rad) is kept along the normal in the pair's history and carried to the new normal each
// step. Sliding and twisting share one limit, as they share the patch's friction: with F the
// tangential spring's force and M the twist spring's torque, a patch sticks while
//
//   (|F| / (mu F_n))^2 + (|M| / (mu F_n <r>))^2 <= 1,
//
// an ellipsoid standing for the patch's limit surface (the friction of a patch that slides
// and spins at once is less than either alone: Contensou's effect; the ellipsoid is the
// usual approximation of the exact surface, Goyal, Ruina and Papadopoulos, Wear 143 (1991)
// 307-330). Beyond it both springs are cut back by one factor, onto it, and no dashpot acts.
// A die spinning about the centre of its face slides around it at once and meets the twist
// limit; a small offset of the centre no longer adds the full sliding friction mu F_n.
//
// The patch: for rounded polyhedra, the convex polygon of the pair's contact points in the
// plane normal to the contact (a segment for two points; no patch, no twist, for one); for
// the volume law, a disc of the overlap's vector area. Units: SI.
#pragma once
#include "collision/contact.h"
#include "contact/materials.h"

namespace facet {

struct PatchMoments {
  double mean_r = 0;   // <r> (m)
  double mean_r2 = 0;  // <r^2> (m^2)
  bool any() const { return mean_r2 > 0; }
};

// The moments about `center` of the convex hull of the n points projected on the plane
// through `center` normal to `normal` (unit), taken as a uniform area (a uniform line for
// collinear points).
PatchMoments patchMoments(const ContactPoint* pts, int n, const Vec3& center, const Vec3& normal);

// A disc of area `area` (m^2) about its centre: <r> = 2/3 sqrt(area / pi), <r^2> = area / (2 pi).
PatchMoments discMoments(double area);

// The friction of a patch (sliding and twisting, under one limit) on body b: the force (N, at
// the patch's centre) and the torque about n (N m); a gets the opposite of both. vt: the
// tangential velocity of b relative to a at the centre (m/s); w_rel_n = (w_b - w_a) . n
// (rad/s); kt (N/m), f_rep (N), dt (s), m_eff (kg) and i_eff (kg m^2) as for the springs.
// Updates both springs: `slide` (m, in the tangent plane) and `twist` (rad, along n).
struct PatchFriction {
  Vec3 force = Vec3::Zero();
  double torque = 0;
};
PatchFriction patchFriction(const PairParams& p, double kt, double f_rep, const Vec3& n,
                            const Vec3& vt, double w_rel_n, double dt, double m_eff, double i_eff,
                            const PatchMoments& m, Vec3& slide, Vec3& twist);

}  // namespace facet
