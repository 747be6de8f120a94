#include "core/model.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "contact/restitution.h"
#include "contact/volume_law.h"
#include "geometry/mass_properties.h"

namespace facet {

int Model::addShape(const Shape& s) {
  shapes.push_back(s);
  if (s.type == ShapeType::Polyhedron) has_poly_ = true;
  return static_cast<int>(shapes.size()) - 1;
}

int Model::addMaterial(const Material& m) {
  materials.push_back(m);
  return static_cast<int>(materials.size()) - 1;
}

int Model::materialIndex(const std::string& name) const {
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return static_cast<int>(i);
  throw ModelError("unknown material '" + name + "'");
}

int Model::addParticle(int shape, int material) {
  const Shape& s = shapes.at(shape);
  if (s.type == ShapeType::Plane) throw ModelError("a plane cannot be a particle");
  Body b;
  b.shape = shape;
  b.material = material;
  b.mobility = Mobility::Dynamic;
  const double rho = materials.at(material).density;
  b.mass = rho * s.volume;
  b.inertia = rho * s.inertia_per_density;
  b.isotropic = (b.inertia.maxCoeff() - b.inertia.minCoeff()) <= 1e-9 * b.inertia.maxCoeff();
  bodies.push_back(b);
  finalized_ = false;
  return static_cast<int>(bodies.size()) - 1;
}

int Model::addWall(int shape, int material, const Vec3& x, const Quat& q, const Motion& motion) {
  Body b;
  b.shape = shape;
  b.material = material;
  b.mobility = motion.type == Motion::None ? Mobility::Static : Mobility::Kinematic;
  b.motion = motion;
  b.x0 = x;
  b.q0 = q.normalized();
  bodies.push_back(b);
  finalized_ = false;
  return static_cast<int>(bodies.size()) - 1;
}

namespace {

struct Species {
  int shape, material;
  double m_n, m_t;  // effective masses for normal and tangential loads (kg); 0 for walls
  int points;       // largest number of contact points this body brings to a patch
  bool wall;
  bool operator<(const Species& o) const {
    return std::tie(shape, material, wall) < std::tie(o.shape, o.material, o.wall);
  }
};

}  // namespace

void Model::finalize(double impact_speed) {
  if (materials.empty()) throw ModelError("the model has no materials");
  pairs_ = PairTable(materials, pair_overrides);
  stability_ = StabilityInfo{};
  // The distinct species present: bodies alike in shape, material and mobility.
  std::set<Species> species;
  for (const Body& b : bodies) {
    const Shape& s = shapes[b.shape];
    if (s.type == ShapeType::Disc && !options.two_d)
      throw ModelError("shape '" + s.name + "' is a disc, which only a 2D scene can use");
    Species k{b.shape, b.material, 0, 0, 1, b.mobility != Mobility::Dynamic};
    if (!k.wall) {
      const double imin = b.inertia.minCoeff();
      const double rho = isRound(s.type) ? s.sweep_radius : s.bounding_radius;
      // A contact at lever arm rho loads the body through 1/m + rho^2 / I_min at worst.
      k.m_t = 1.0 / (1.0 / b.mass + rho * rho / imin);
      k.m_n = isRound(s.type) ? b.mass : k.m_t;
    }
    if (s.type == ShapeType::Polyhedron) k.points = s.core.maxFaceVertices();
    species.insert(k);
  }
  double dtc = 1e300, tc = 1e300;
  auto firstBody = [&](const Species& k) -> const Body* {
    for (const Body& b : bodies)
      if (b.shape == k.shape && b.material == k.material && b.mobility == Mobility::Dynamic)
        return &b;
    return nullptr;
  };
  for (auto i = species.begin(); i != species.end(); ++i) {
    if (i->wall) continue;
    for (auto j = species.begin(); j != species.end(); ++j) {
      if (!j->wall && *j < *i) continue;  // each particle pair once
      const PairParams& p = pairs_.get(i->material, j->material);
      const Shape& si = shapes[i->shape];
      const Shape& sj = shapes[j->shape];
      const double inv_n = 1.0 / i->m_n + (j->wall ? 0.0 : 1.0 / j->m_n);
      const double inv_t = 1.0 / i->m_t + (j->wall ? 0.0 : 1.0 / j->m_t);
      const Body* bj = j->wall ? nullptr : firstBody(*j);
      const double mstar = 1.0 / (1.0 / firstBody(*i)->mass + (bj ? 1.0 / bj->mass : 0.0));
      // A face-face patch has at most as many corners as its two faces together.
      const int points =
          sj.type == ShapeType::Plane ? i->points : std::max(1, i->points + j->points - 1);
      const double ri = si.sweep_radius;
      const double rj = sj.type == ShapeType::Plane ? 0.0 : sj.sweep_radius;
      const double rstar = (ri > 0 && rj > 0) ? ri * rj / (ri + rj) : std::max(ri, rj);
      double kn = p.kn, kt = p.kt, contact = 0;
      int wrench_points = points;
      std::string volume_note;
      if (usesVolumeLaw(options, si, sj, p.law)) {
        // The law's energy is of the overlap alone: it has no gap for cohesion to act across.
        if (p.fc > 0)
          throw ModelError("cohesion between materials '" + materials[i->material].name +
                           "' and '" + materials[j->material].name + "' (shapes '" + si.name +
                           "' and '" + sj.name +
                           "'): the volume law for sharp polyhedra has no cohesion (it acts on "
                           "the overlap and has no gap to attract across); give the particles a "
                           "rounding (m), or drop cohesion_force and cohesion_distance");
        const bool sharp_j = isSharpSolid(sj);
        // The volume law (contact/volume_law.h): one wrench, whose stiffness kn (|S| / A)^2
        // grows with the overlap's vector area |S|, at most half the smaller surface.
        const double A = volumeLawArea(si.volume, sharp_j ? sj.volume : 0);
        const double smax =
            volumeLawMaxArea(si.core.surfaceArea(), sharp_j ? sj.core.surfaceArea() : 0);
        kn = p.kn * (smax / A) * (smax / A);
        wrench_points = 1;
        std::ostringstream v;
        v << " (the volume law: kn (|S|max / A)^2 with |S|max " << smax << " m^2, A " << A
          << " m^2)";
        volume_note = v.str();
      }
      if (p.law == NormalLaw::Hertz) {
        // Stiffness at the peak overlap of an impact at `impact_speed`.
        const double R = std::max(rstar, 1e-12);
        const double dmax =
            std::pow(15 * mstar * impact_speed * impact_speed / (16 * p.E_eff * std::sqrt(R)), 0.4);
        kn = 2 * p.E_eff * std::sqrt(R * dmax);
        kt = 8 * p.G_eff * std::sqrt(R * dmax);
        contact = 2.87 * std::pow(mstar * mstar / (R * p.E_eff * p.E_eff * impact_speed), 0.2);
      } else {
        // A face-face contact (the volume law's kn d: the study's spring).
        contact = linearContactTime(p.zeta, p.kn, mstar);
      }
      // A polyhedron's patch adds the twisting spring kt <r^2> (contact/twist.h), <r^2> at
      // most the smaller bounding radius squared, on the two moments of inertia.
      double twist = 0;
      if (si.type == ShapeType::Polyhedron && (j->wall || sj.type == ShapeType::Polyhedron)) {
        const double r =
            j->wall ? si.bounding_radius : std::min(si.bounding_radius, sj.bounding_radius);
        twist =
            kt * r * r *
            (1.0 / firstBody(*i)->inertia.minCoeff() + (bj ? 1.0 / bj->inertia.minCoeff() : 0.0));
      }
      // Upper bound of the pair's highest frequency: lambda_max(M^-1 K) <= sum of the parts.
      const double w2 = wrench_points * kn * inv_n + kt * inv_t + twist;
      const double zeta = p.law == NormalLaw::Linear ? p.zeta : 0.0;
      const double dt_pair = 2.0 / std::sqrt(w2) * (std::sqrt(1 + zeta * zeta) - zeta);
      if (dt_pair < dtc) {
        std::ostringstream why;
        why << si.name << " ('" << materials[i->material].name << "') against "
            << (j->wall ? "wall " : "") << sj.name << " ('" << materials[j->material].name
            << "'): kn = " << kn << " N/m" << volume_note << " at up to " << wrench_points
            << " points, kt = " << kt << " N/m, effective masses " << 1.0 / inv_n
            << " kg (normal) and " << 1.0 / inv_t << " kg (tangential)";
        if (twist > 0) why << ", twisting kt r^2 (1/I_a + 1/I_b) = " << twist << " 1/s^2";
        why << ", damping ratio " << zeta;
        dtc = dt_pair;
        stability_.limiting = why.str();
      }
      tc = std::min(tc, contact);
    }
  }
  stability_.dt_critical = dtc;
  stability_.contact_time = tc;
  if (options.auto_dt_steps_per_contact > 0)
    options.dt = autoTimeStep(options.auto_dt_steps_per_contact);
  if (!(options.dt > 0) || !std::isfinite(options.dt))
    throw ModelError("time step dt = " + std::to_string(options.dt) +
                     " s is invalid; expected > 0");
  stability_.steps_per_contact = tc / options.dt;
  for (const Body& b : bodies)
    if (b.mobility != Mobility::Dynamic && shapes[b.shape].type == ShapeType::Polyhedron)
      stability_.thinnest_wall =
          std::min(stability_.thinnest_wall,
                   shapes[b.shape].thin ? 0.0 : 2 * shapes[b.shape].core.inradius());
  if (dtc < 1e300 && options.dt > dtc) {
    std::ostringstream s;
    s << "time step dt = " << options.dt << " s exceeds the stability limit " << dtc
      << " s of the stiffest, lightest "
      << "contact, " << stability_.limiting << "; use dt <= " << dtc << " s (contact time " << tc
      << " s)";
    if (!options.allow_unstable) throw ModelError(s.str());
    stability_.warnings.push_back(s.str() + " (allowed: allow_unstable)");
  }
  if (tc < 1e300 && stability_.steps_per_contact > 200) {
    std::ostringstream s;
    s << stability_.steps_per_contact << " steps per contact (dt " << options.dt
      << " s): more than 200 buy no accuracy; the drop-test study "
         "(scenes/studies/drop_sphere_dt.toml) has e within 0.15 % from 50 steps";
    stability_.warnings.push_back(s.str());
  }
  for (const Body& b : bodies) {
    const Shape& sh = shapes[b.shape];
    if (b.mobility == Mobility::Dynamic && sh.type == ShapeType::Polyhedron &&
        sh.sweep_radius == 0) {
      stability_.warnings.push_back(
          options.sharp_law == SharpLaw::Points
              ? "sharp particles ('" + sh.name +
                    "', no rounding) with sharp_law = \"points\": in the small-hopper study "
                    "(scenes/studies/small_hopper_methods.toml) sharp cubes overlapped past the "
                    "guards and gained energy at the study's stiffness; the volume law "
                    "(sharp_law = \"volume\") conserves energy"
              : "sharp particles ('" + sh.name +
                    "', no rounding) under the volume law: a vertex sinks far deeper than a "
                    "face before it stores the same energy (a d6 vertex at 1 m/s about 4 mm, "
                    "its face 0.2 mm; README, The method)");
      break;
    }
  }
  if (has_poly_ && options.single_point)
    stability_.warnings.push_back(
        "contact_points = \"deepest\": one point per pair lets a resting face rock "
        "(tests/test_failure.cpp) and is not the study's multi-point model");
  if (tc < 1e300 && stability_.steps_per_contact < 20) {
    std::ostringstream s;
    s << "only " << stability_.steps_per_contact << " steps per contact (contact time " << tc
      << " s, dt " << options.dt << " s); about 20 or more are needed for accurate restitution";
    stability_.warnings.push_back(s.str());
  }
  deriveStepConstants();
  finalized_ = true;
}

void Model::addMeshTopology(const std::vector<int>& tri_bodies,
                            const std::vector<std::array<int, 3>>& tris) {
  const int mesh = facets.empty() ? 0 : facets.back().mesh + 1;
  if (facet_of.size() < bodies.size()) facet_of.resize(bodies.size(), -1);
  const int first = static_cast<int>(facets.size());
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> edges;  // (v, w) -> (tri, k)
  std::map<int, std::vector<std::pair<int, int>>> verts;                  // v -> (body, k)
  for (size_t t = 0; t < tris.size(); ++t) {
    facets.push_back(MeshFacet{});
    facets.back().mesh = mesh;
    facet_of[tri_bodies[t]] = first + static_cast<int>(t);
    for (int k = 0; k < 3; ++k) {
      const int v = tris[t][k], w = tris[t][(k + 1) % 3];
      edges[{std::min(v, w), std::max(v, w)}].emplace_back(static_cast<int>(t), k);
      verts[v].emplace_back(tri_bodies[t], k);
    }
  }
  for (const auto& [edge, uses] : edges)
    if (uses.size() == 2)  // a manifold edge; more than two triangles: each keeps its own
      for (int u : {0, 1})
        facets[first + uses[u].first].edge_neighbour[uses[u].second] =
            tri_bodies[uses[1 - u].first];
  for (size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) facets[first + t].at_vertex[k] = verts[tris[t][k]];
}

double Model::autoTimeStep(double steps_per_contact) const {
  const double dt =
      std::min(stability_.contact_time / steps_per_contact, 0.5 * stability_.dt_critical);
  // Two significant digits, rounded down: a readable step.
  const double p = std::pow(10.0, std::floor(std::log10(dt)) - 1);
  return std::floor(dt / p) * p;
}

void Model::setTimeStep(double dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw ModelError("time step dt = " + std::to_string(dt) + " s is invalid; expected > 0");
  if (stability_.dt_critical < 1e300 && dt > stability_.dt_critical && !options.allow_unstable) {
    std::ostringstream s;
    s << "time step dt = " << dt << " s exceeds the stability limit " << stability_.dt_critical
      << " s (" << stability_.limiting << ")";
    throw ModelError(s.str());
  }
  options.dt = dt;
  stability_.steps_per_contact = stability_.contact_time / dt;
}

void Model::deriveStepConstants() {
  cohesion_reach_m_ = 0;
  cohesion_energy_per_point_J_ = 0;
  for (int i = 0; i < pairs_.size(); ++i)
    for (int j = 0; j < pairs_.size(); ++j) {
      const PairParams& p = pairs_.get(i, j);
      cohesion_reach_m_ = std::max(cohesion_reach_m_, p.dc);
      if (p.fc > 0) {
        const double k = p.law == NormalLaw::Linear ? p.kn : 1e300;
        cohesion_energy_per_point_J_ =
            std::max(cohesion_energy_per_point_J_, p.fc * p.dc / 2 + p.fc * p.fc / (2 * k));
      }
    }
  body_size_m_.assign(bodies.size(), 1e300);
  planes_.clear();
  energy_scale_J_ = 0;
  for (size_t i = 0; i < bodies.size(); ++i) {
    const Shape& s = shapes[bodies[i].shape];
    if (isRound(s.type))
      body_size_m_[i] = s.sweep_radius;
    else if (s.type == ShapeType::Polyhedron && !s.thin)
      body_size_m_[i] = s.core.inradius() + s.sweep_radius;
    if (s.type == ShapeType::Plane) planes_.push_back(static_cast<int>(i));
    if (bodies[i].mobility == Mobility::Dynamic)
      energy_scale_J_ += bodies[i].mass * options.gravity.norm() * body_size_m_[i];
  }
}

}  // namespace facet
