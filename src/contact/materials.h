// Materials and the pair table. Pair values are derived once, when the model is built, so
// the force loop only looks them up.
#pragma once
#include <string>
#include <vector>

#include "geometry/errors.h"

namespace facet {

enum class NormalLaw { Linear, Hertz };

// What a scene gives for one material. Linear-law values are per contact point.
struct Material {
  std::string name;
  double density = 1000;  // (kg/m^3)
  // Linear spring-dashpot law.
  double kn = 5e4;          // normal stiffness per contact point (N/m)
  double kt_over_kn = 1.0;  // tangential stiffness / normal stiffness (-)
  // Hertz-Mindlin law.
  double youngs = 0;          // Young's modulus (Pa); > 0 selects Hertz-Mindlin for this material
  double poisson = 0.3;       // Poisson's ratio (-)
  double restitution = 0.5;   // coefficient of restitution e, in (0, 1] (-)
  double friction = 0.5;      // Coulomb sliding friction mu >= 0 (-)
  double rolling = 0;         // rolling friction mu_r >= 0 (-), spheres only
  double cohesion_force = 0;  // largest attraction F_c (N), 0 = no cohesion
  double cohesion_distance = 0;  // range of attraction outside contact (m)
};

// Values for a pair of materials (the combination rules below, or an explicit override).
struct PairParams {
  NormalLaw law = NormalLaw::Linear;
  double kn = 0;             // (N/m), linear law
  double kt = 0;             // (N/m), linear law
  double zeta = 0;           // damping ratio giving the requested e with the force clamped at 0 (-)
  double e = 0.5;            // restitution (-)
  double mu = 0.5;           // sliding friction (-)
  double mu_roll = 0;        // rolling friction (-)
  double fc = 0;             // cohesion force (N)
  double dc = 0;             // cohesion distance (m)
  double E_eff = 0;          // effective modulus E* (Pa), Hertz
  double G_eff = 0;          // effective shear modulus G* (Pa), Hertz
  double hertz_damping = 0;  // dimensionless Hertz damping (see restitution.h)
};

// Explicit pair override (particle-wall values that differ from the combination rule).
struct PairOverride {
  std::string a, b;
  double restitution = -1;  // < 0: keep the combined value
  double friction = -1;
  double rolling = -1;
};

class PairTable {
 public:
  PairTable() = default;
  // Checks every material's ranges (ModelError naming the material, key, value and the
  // allowed range) and builds the n x n table.
  PairTable(const std::vector<Material>& materials, const std::vector<PairOverride>& overrides);
  const PairParams& get(int ma, int mb) const { return table_[ma * n_ + mb]; }
  int size() const { return n_; }

 private:
  int n_ = 0;
  std::vector<PairParams> table_;
};

void validateMaterial(const Material& m);

}  // namespace facet
