#include "contact/laws.h"

#include <algorithm>
#include <cmath>

namespace facet {

NormalForce normalForce(const PairParams& p, double d, double drate, double m_eff, double r_eff,
                        double scale, double damp_scale) {
  NormalForce f;
  if (d > 0) {
    if (p.law == NormalLaw::Linear) {
      const double k = p.kn * scale;
      const double c = 2 * p.zeta * std::sqrt(k * m_eff) * damp_scale;
      f.repulsive = std::max(0.0, k * d + c * drate);
    } else {
      const double kh = 4.0 / 3.0 * p.E_eff * std::sqrt(r_eff) * scale;
      const double sd = std::sqrt(d);
      f.repulsive = std::max(0.0, kh * d * sd + damp_scale * p.hertz_damping *
                                                    std::sqrt(m_eff * kh) * std::sqrt(sd) * drate);
    }
  }
  if (p.fc > 0 && d > -p.dc) f.cohesive = p.fc * std::min(1.0, 1.0 + d / p.dc) * scale;
  return f;
}

double tangentialStiffness(const PairParams& p, double depth, double r_eff) {
  if (p.law == NormalLaw::Hertz) return 8 * p.G_eff * std::sqrt(r_eff * std::max(depth, 0.0));
  return p.kt;
}

ContactStiffness contactStiffness(const PairParams& p, double depth, double r_eff) {
  if (p.law == NormalLaw::Hertz) {
    const double root = std::sqrt(r_eff * std::max(depth, 0.0));
    return {8 * p.G_eff * root, 2 * p.E_eff * root};
  }
  return {p.kt, p.kn};
}

Vec3 tangentialForce(const PairParams& p, double f_rep, const Vec3& n, const Vec3& vt, double dt,
                     double m_eff, double depth, double r_eff, Vec3& spring) {
  return tangentialForce(p, tangentialStiffness(p, depth, r_eff), f_rep, n, vt, dt, m_eff, spring);
}

Vec3 tangentialForce(const PairParams& p, double kt, double f_rep, const Vec3& n, const Vec3& vt,
                     double dt, double m_eff, Vec3& spring) {
  rotateIntoPlane(spring, n);
  spring += vt * dt;
  if (kt <= 0) {
    spring.setZero();
    return Vec3::Zero();
  }
  const Vec3 fs = -kt * spring;
  const double cap = p.mu * f_rep;
  const double fsn = fs.norm();
  if (fsn > cap) {
    if (fsn > 0) spring *= cap / fsn;
    return -kt * spring;
  }
  const double ct = 2 * p.zeta * std::sqrt(kt * m_eff);
  return fs - ct * vt;
}

double normalStiffness(const PairParams& p, double depth, double r_eff) {
  if (p.law == NormalLaw::Linear) return p.kn;
  // d/dd of (4/3) E* sqrt(R*) d^(3/2).
  return 2 * p.E_eff * std::sqrt(r_eff * std::max(depth, 0.0));
}

Vec3 rollingTorque(const PairParams& p, double f_rep, const Vec3& n, const Vec3& w_rel, double dt,
                   double depth, double r_eff, Vec3& spring) {
  if (p.mu_roll <= 0) return Vec3::Zero();
  return rollingTorque(p, normalStiffness(p, depth, r_eff), f_rep, n, w_rel, dt, r_eff, spring);
}

Vec3 rollingTorque(const PairParams& p, double kn, double f_rep, const Vec3& n, const Vec3& w_rel,
                   double dt, double r_eff, Vec3& spring) {
  if (p.mu_roll <= 0) return Vec3::Zero();
  rotateIntoPlane(spring, n);
  spring += (w_rel - n * n.dot(w_rel)) * dt;
  const double kr = 2.25 * kn * p.mu_roll * p.mu_roll * r_eff * r_eff;
  const double cap = p.mu_roll * r_eff * f_rep;
  const double len = spring.norm();
  if (kr * len > cap) spring *= (len > 0 ? cap / (kr * len) : 0.0);
  return -kr * spring;
}

}  // namespace facet
