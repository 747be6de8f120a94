// Damping that gives a requested coefficient of restitution, for the force law the code
// actually uses: the repulsive normal force kn d + cn d' is clamped at zero (it never pulls
// the bodies together), so the contact ends when that force reaches zero, before the
// overlap does. That raises e above the textbook exp(-pi zeta / sqrt(1 - zeta^2)).
//
// Linear law, m d'' + c d' + k d = 0, gamma = c / 2m, w0^2 = k/m, zeta = gamma / w0.
// Underdamped (w^2 = w0^2 - gamma^2): force ends at w t* = pi - atan2(2 gamma w, w^2 - gamma^2)
// and e = exp(-gamma t*). Overdamped (W^2 = gamma^2 - w0^2): t* = atanh(2 gamma W /
// (gamma^2 + W^2)) / W and again e = exp(-gamma t*). (Derived here; the same result is in
// Schwager and Poeschel, Phys. Rev. E 78, 051304 (2008).)
#pragma once

namespace facet {

// e(zeta) for the clamped linear spring-dashpot, zeta >= 0.
double linearRestitution(double zeta);
// Inverse of linearRestitution: zeta for a requested e in (0, 1].
double linearDampingRatio(double e);
// Duration of the repulsive force (s) and peak overlap (m) for impact speed v0 (m/s),
// effective mass m (kg) and stiffness k (N/m).
double linearContactTime(double zeta, double k, double m);
double linearPeakOverlap(double zeta, double k, double m, double v0);

// Hertz law with Tsuji-type damping: F = kh d^1.5 + a sqrt(m kh) d^0.25 d', kh = 4/3 E* sqrt(R*).
// The resulting e depends on the dimensionless a only (not on speed); it is computed by
// integrating the scaled equation of motion (RK4, 20000 steps) with the same clamp.
double hertzRestitution(double a);
double hertzDampingFactor(double e);

}  // namespace facet
