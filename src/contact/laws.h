// Contact laws as parts, applied in a fixed order per contact: normal (repulsion, then
// cohesion), tangential (reads the normal force for its Coulomb cap), rolling (spheres).
//
// Normal, linear: F_rep = max(0, kn d + cn d'), cn = 2 zeta sqrt(kn m*), zeta from e with the
//   clamp included (restitution.h). Hertz: F_rep = max(0, kh d^1.5 + a sqrt(m* kh) d^0.25 d'),
//   kh = 4/3 E* sqrt(R*), a from e (restitution.h).
// Cohesion (when fc > 0): an attraction F_coh = fc for d >= 0, falling linearly to zero at
//   d = -dc (a gap of dc). Net force F_rep - F_coh: attractive near first contact, zero at
//   the equilibrium overlap fc / kn (linear, no load), repulsive deeper. Pull-off force fc.
//   The law is a function of d alone (plus damping), so a damping-free approach and
//   separation returns the energy it took.
// Tangential: spring xi (rotated into the current tangent plane each step), F = -kt xi -
//   ct v_t; when |kt xi| exceeds mu F_rep the spring is cut back to the cap and the force is
//   the cap (sliding, no damping). kt linear: from the material; Mindlin: 8 G* sqrt(R* d).
// Rolling (spheres): angular spring on the relative rolling rotation, kr = 2.25 kn mu_r^2 R*^2
//   (Ai et al., Powder Technol. 206 (2011) 269), capped at mu_r R* F_rep.
#pragma once
#include "contact/materials.h"
#include "geometry/types.h"

namespace facet {

struct NormalForce {
  double repulsive = 0;  // >= 0 (N)
  double cohesive = 0;   // >= 0 (N), attraction
  double net() const { return repulsive - cohesive; }
};

// `scale` multiplies stiffness and damping (the patch law's corner count C); `damp_scale`
// multiplies the damping alone (the onset correction, see onsetDampingScale).
NormalForce normalForce(const PairParams& p, double depth, double depth_rate, double m_eff,
                        double r_eff, double scale = 1, double damp_scale = 1);

// The dashpot force jumps from 0 to c v at first touch. Kick-drift-kick applies each force
// sample for one step around its time, so a contact that began a fraction of a step before
// the first sample gets the wrong damping impulse, a first-order error in e (about 2 % at
// 100 steps per contact). On the first step of a contact this returns the factor that makes
// the damping impulse match the time actually spent in contact: 1/2 + depth / (rate dt).
inline double onsetDampingScale(double depth, double depth_rate, double dt) {
  if (depth_rate <= 0 || depth <= 0) return 1.0;
  const double f = depth / (depth_rate * dt);
  return 0.5 + (f < 1 ? f : 1.0);
}

// The tangential stiffness (N/m): kt of the pair (linear), Mindlin's 8 G* sqrt(R* d) (Hertz).
double tangentialStiffness(const PairParams& p, double depth, double r_eff);

// Tangential force on body b (N); updates `spring` (m). n from a to b; vt = tangential
// velocity of b relative to a at the contact (m/s).
Vec3 tangentialForce(const PairParams& p, double f_rep, const Vec3& n, const Vec3& vt, double dt,
                     double m_eff, double depth, double r_eff, Vec3& spring);

// The normal law's tangent stiffness at depth d (N/m): kn (linear), 2 E* sqrt(R* d) (Hertz,
// the derivative of (4/3) E* sqrt(R*) d^(3/2)).
double normalStiffness(const PairParams& p, double depth, double r_eff);

// Rolling-resistance torque on body a (N m); b gets the opposite. w_rel = w_a - w_b. The
// spring-with-limit of Ai et al. (Powder Technol. 206 (2011) 269): stiffness
// kr = 2.25 kn mu_r^2 R*^2 with kn the normal law's tangent stiffness at `depth` (m), torque
// capped at mu_r R* f_rep.
Vec3 rollingTorque(const PairParams& p, double f_rep, const Vec3& n, const Vec3& w_rel, double dt,
                   double depth, double r_eff, Vec3& spring);

// A contact's two tangent stiffnesses at `depth` (N/m), as tangentialStiffness and
// normalStiffness give them, from one square root (Hertz), and the two laws above with them
// given: one contact's springs at the cost of one root instead of three.
struct ContactStiffness {
  double kt;  // tangentialStiffness
  double kn;  // normalStiffness
};
ContactStiffness contactStiffness(const PairParams& p, double depth, double r_eff);
Vec3 tangentialForce(const PairParams& p, double kt, double f_rep, const Vec3& n, const Vec3& vt,
                     double dt, double m_eff, Vec3& spring);
Vec3 rollingTorque(const PairParams& p, double kn, double f_rep, const Vec3& n, const Vec3& w_rel,
                   double dt, double r_eff, Vec3& spring);

// Keeps a history vector in the tangent plane of n with its length unchanged.
inline void rotateIntoPlane(Vec3& s, const Vec3& n) {
  const double len = s.norm();
  if (len == 0) return;
  s -= n * n.dot(s);
  const double l2 = s.norm();
  if (l2 > 0) s *= len / l2;
}

}  // namespace facet
