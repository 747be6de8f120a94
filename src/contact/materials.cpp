#include "contact/materials.h"

#include <cmath>
#include <sstream>

#include "contact/restitution.h"

namespace facet {
namespace {

void require(bool ok, const Material& m, const char* key, double value, const char* expected) {
  if (ok) return;
  std::ostringstream s;
  s << "material '" << m.name << "': " << key << " = " << value << " is invalid; expected "
    << expected;
  throw ModelError(s.str());
}

}  // namespace

void validateMaterial(const Material& m) {
  require(m.density > 0 && std::isfinite(m.density), m, "density", m.density, "> 0 kg/m^3");
  require(m.restitution > 0 && m.restitution <= 1, m, "restitution", m.restitution,
          "a value in (0, 1]");
  require(m.friction >= 0 && std::isfinite(m.friction), m, "friction", m.friction, ">= 0");
  require(m.rolling >= 0 && std::isfinite(m.rolling), m, "rolling", m.rolling, ">= 0");
  require(m.cohesion_force >= 0, m, "cohesion_force", m.cohesion_force, ">= 0 N");
  require(m.cohesion_distance >= 0, m, "cohesion_distance", m.cohesion_distance, ">= 0 m");
  require(m.cohesion_force == 0 || m.cohesion_distance > 0, m, "cohesion_distance",
          m.cohesion_distance, "> 0 m when cohesion_force > 0");
  if (m.youngs > 0) {
    require(m.poisson > -1 && m.poisson < 0.5, m, "poisson", m.poisson, "a value in (-1, 0.5)");
  } else {
    require(m.youngs == 0, m, "youngs", m.youngs, ">= 0 Pa (0 selects the linear law)");
    require(m.kn > 0 && std::isfinite(m.kn), m, "kn", m.kn, "> 0 N/m");
    require(m.kt_over_kn >= 0, m, "kt_over_kn", m.kt_over_kn, ">= 0");
  }
}

PairTable::PairTable(const std::vector<Material>& mats,
                     const std::vector<PairOverride>& overrides) {
  for (const Material& m : mats) validateMaterial(m);
  n_ = static_cast<int>(mats.size());
  table_.resize(n_ * n_);
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) {
      const Material& a = mats[i];
      const Material& b = mats[j];
      PairParams p;
      const bool hertz = a.youngs > 0 || b.youngs > 0;
      if (hertz && !(a.youngs > 0 && b.youngs > 0))
        throw ModelError(
            "materials '" + a.name + "' and '" + b.name +
            "': one uses Hertz-Mindlin (youngs > 0), the other the linear law; give both a youngs");
      p.law = hertz ? NormalLaw::Hertz : NormalLaw::Linear;
      // Springs in series for the linear law; harmonic combination is the usual DEM choice.
      if (!hertz) {
        p.kn = a.kn * b.kn / (a.kn + b.kn) * 2;  // equal materials keep their kn
        const double kta = a.kn * a.kt_over_kn, ktb = b.kn * b.kt_over_kn;
        p.kt = (kta + ktb > 0) ? kta * ktb / (kta + ktb) * 2 : 0;
      } else {
        p.E_eff =
            1.0 / ((1 - a.poisson * a.poisson) / a.youngs + (1 - b.poisson * b.poisson) / b.youngs);
        p.G_eff = 1.0 / (2 * (2 - a.poisson) * (1 + a.poisson) / a.youngs +
                         2 * (2 - b.poisson) * (1 + b.poisson) / b.youngs);
      }
      p.e = std::min(a.restitution, b.restitution);
      p.mu = std::min(a.friction, b.friction);
      p.mu_roll = std::max(a.rolling, b.rolling);
      p.fc = std::max(a.cohesion_force, b.cohesion_force);
      p.dc = std::max(a.cohesion_distance, b.cohesion_distance);
      table_[i * n_ + j] = p;
    }
  for (const PairOverride& o : overrides) {
    int ia = -1, ib = -1;
    for (int i = 0; i < n_; ++i) {
      if (mats[i].name == o.a) ia = i;
      if (mats[i].name == o.b) ib = i;
    }
    if (ia < 0 || ib < 0)
      throw ModelError("pair override '" + o.a + "'-'" + o.b + "': unknown material '" +
                       (ia < 0 ? o.a : o.b) + "'");
    for (PairParams* p : {&table_[ia * n_ + ib], &table_[ib * n_ + ia]}) {
      if (o.restitution >= 0) {
        if (!(o.restitution > 0 && o.restitution <= 1))
          throw ModelError("pair '" + o.a + "'-'" + o.b +
                           "': restitution = " + std::to_string(o.restitution) +
                           " is invalid; expected a value in (0, 1]");
        p->e = o.restitution;
      }
      if (o.friction >= 0) p->mu = o.friction;
      if (o.rolling >= 0) p->mu_roll = o.rolling;
    }
  }
  for (PairParams& p : table_) {
    if (p.law == NormalLaw::Linear)
      p.zeta = linearDampingRatio(p.e);
    else
      p.hertz_damping = hertzDampingFactor(p.e);
  }
}

}  // namespace facet
