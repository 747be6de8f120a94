// The model: everything built once from a scene and read-only while stepping (shapes,
// bodies' mass properties, materials and the pair table, walls and their motions, options).
// The mutable part lives in State (core/state.h). Units: SI.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "contact/materials.h"
#include "geometry/shape.h"

namespace facet {

// How a body moves: integrated from its forces (a particle), never (a fixed wall), or along
// its prescribed Motion (a moving wall).
enum class Mobility { Dynamic, Static, Kinematic };

// Prescribed motion of a static or kinematic body (walls). Pose(t) = (R(t) R0, x(t)).
struct Motion {
  enum Type { None, Linear, Rotation, Sine } type = None;
  Vec3 velocity = Vec3::Zero();       // Linear: (m/s)
  Vec3 axis = Vec3::UnitZ();          // Rotation: unit axis through `pivot`; Sine: direction
  Vec3 pivot = Vec3::Zero();          // Rotation: point on the axis (m)
  double rate = 0;                    // Rotation: (rad/s)
  double amplitude = 0;               // Sine: (m)
  double frequency = 0;               // Sine: (Hz)
  double phase = 0;                   // Sine: phi (rad); displacement A (sin(w t + phi) - sin phi)
  double t_start = 0, t_end = 1e300;  // motion acts between these times (s)
};

struct Body {
  int shape = 0;
  int material = 0;
  Mobility mobility = Mobility::Dynamic;
  double mass = 0;              // (kg); 0 for walls
  Vec3 inertia = Vec3::Zero();  // principal moments in the body frame (kg m^2)
  bool isotropic = false;       // sphere-like inertia: rotation has the closed form
  Motion motion;                // walls only
  double removed_at = 1e300;    // a gate: the wall stops existing at this time (s)
  Vec3 x0 = Vec3::Zero();       // initial position (m), walls' reference pose
  Quat q0 = Quat::Identity();
};

// How multi-point polyhedral contacts turn into forces.
enum class PatchLaw {
  PerPoint,  // the seed model: the same spring-dashpot at every contact point
  Area,      // face-face patches: force from the integrated overlap, continuous (patch.h)
};
// How sharp polyhedra (no rounding) touch each other and plane walls.
enum class SharpLaw {
  Volume,  // an energy of the exact overlap volume (contact/volume_law.h): conserves energy
  Points,  // a spring-dashpot at each point of the clipped patch, as rounded dice (gains
           // energy when the deepest feature changes)
};
enum class FrictionMode {
  PerPair,         // one tangential spring per pair, at the pair's centre of normal force
  PerPairDeepest,  // the seed model: one spring per pair at the deepest point (see world.cpp)
  PerPoint,        // one spring per contact point, capped by that point's normal force
};

// How the exact manifolds of rounded polyhedron pairs are found; every method gives the
// same contact points (collision/exact_manifold.h).
enum class ManifoldMethod {
  Coherent,    // the slab along the pair's last contact direction, and pairs skipped while
               // a bound on how far they moved since stays below their measured gap
  Exhaustive,  // the first implementation, every pair every step (the benchmark's baseline)
  Validate,    // Coherent, checked every step against full enumeration (slow; for tests)
};

struct Options {
  double dt = 1e-5;  // time step (s)
  // > 0: finalize() chooses dt itself, the shortest contact time / this many steps, at most
  // half the critical step, to two significant digits rounded down (the scenes' dt = "auto").
  double auto_dt_steps_per_contact = 0;
  Vec3 gravity = Vec3(0, 0, -9.81);  // (m/s^2)
  bool two_d = false;                // 2D: translate in x-z, rotate about y only
  PatchLaw patch_law = PatchLaw::PerPoint;
  SharpLaw sharp_law = SharpLaw::Volume;
  FrictionMode friction_mode = FrictionMode::PerPair;
  double patch_tilt_full = 0.02;      // patch law fully on below this face tilt (rad)
  double patch_tilt_off = 0.05;       // and off above this one, blended between (rad)
  double max_overlap_fraction = 0.2;  // stop when an overlap exceeds this * particle size
  double broadphase_margin = 5e-4;    // AABB fattening for the broadphase (m)
  // > 0: a Verlet list (collision_world.h): Bullet's pairs reused until a body moves half of
  // this (m), the same contacts; 0: Bullet every step; < 0 (default): a tenth of the smallest
  // particle's bounding radius.
  double broadphase_skin = -1;
  double energy_guard_slack = 0.05;  // allowed relative energy gain before stopping
  int guard_every = 100;             // steps between energy checks
  // One contact point per pair (the deepest) instead of the full patch: the cheap model
  // that a study compares against; it lets resting faces rock.
  bool single_point = false;
  // Run a time step above the stability limit (a warning, not an error): for studies of
  // where methods fail. The guards still stop a blow-up.
  bool allow_unstable = false;
  // Stop when a particle moves more than this fraction of the smaller of its own size and
  // the thinnest wall in one step: beyond it, it can pass through a wall unseen.
  double max_step_fraction = 0.5;
  ManifoldMethod manifold = ManifoldMethod::Coherent;
  // Threads of the step's parallel loops (manifolds, poses, plate contacts); 0: every core.
  // The results are the same bits whatever the count.
  int threads = 0;
  // With more than one thread: time the step on one thread and on all of them now and then,
  // and use the faster (core/thread_tuner.h); false keeps to `threads`. On this VM it gained
  // 8 % on its slow hours and cost 2-3 % on its fast ones (README, *The thread tuner*).
  bool thread_tuning = true;
};

// Numbers derived from the model when it is built (the stability guard).
struct StabilityInfo {
  double dt_critical = 0;        // largest stable step (s)
  double contact_time = 0;       // shortest contact duration (s)
  double steps_per_contact = 0;  // contact_time / dt
  double thinnest_wall = 1e300;  // thickness of the thinnest polyhedral wall (m); 0 for a triangle
  std::string limiting;          // which pair and why
  std::vector<std::string> warnings;
};

// A triangle of a mesh wall, with what its neighbours in the mesh are: each triangle is a
// thin wall body of its own, and a sphere on a shared edge or vertex touches several of them
// at one point. The contacts keep one (core/step/collide.cpp, meshContacts).
struct MeshFacet {
  int mesh = 0;                          // which mesh wall (all its triangles share it)
  int edge_neighbour[3] = {-1, -1, -1};  // body across edge k (core vertex k to k + 1), -1 none
  // Per core vertex k: each triangle of the mesh at that vertex, as (body, its vertex index).
  std::vector<std::pair<int, int>> at_vertex[3];
};

// A sharp solid: a polyhedron with no rounding that is not a flat mesh piece.
inline bool isSharpSolid(const Shape& s) {
  return s.type == ShapeType::Polyhedron && s.sweep_radius == 0 && !s.thin;
}
// Whether a pair (a a particle, b a particle or wall) touches through the volume law
// (contact/volume_law.h): both sharp solids, or a sharp solid on a plane, with the linear law
// under sharp_law = "volume". The collision stage and the stability bound both ask this.
inline bool usesVolumeLaw(const Options& o, const Shape& a, const Shape& b, NormalLaw law) {
  return o.sharp_law == SharpLaw::Volume && isSharpSolid(a) &&
         (isSharpSolid(b) || b.type == ShapeType::Plane) && law == NormalLaw::Linear;
}

class Model {
 public:
  std::vector<Shape> shapes;
  std::vector<Material> materials;
  std::vector<PairOverride> pair_overrides;
  std::vector<Body> bodies;
  Options options;
  // Mesh walls: per body, its index into facets, or -1 (not a mesh triangle).
  std::vector<int> facet_of;
  std::vector<MeshFacet> facets;
  int facetOf(int body) const {
    return body < static_cast<int>(facet_of.size()) ? facet_of[body] : -1;
  }
  // Registers the triangles of one mesh wall: bodies[k] is triangle k, whose core vertices
  // are the mesh's vertices tris[k][0..2] in that order.
  void addMeshTopology(const std::vector<int>& bodies, const std::vector<std::array<int, 3>>& tris);

  int addShape(const Shape& s);
  int addMaterial(const Material& m);
  int materialIndex(const std::string& name) const;
  // A dynamic body of `shape` with the material's density.
  int addParticle(int shape, int material);
  int addWall(int shape, int material, const Vec3& x, const Quat& q = Quat::Identity(),
              const Motion& motion = {});

  // Builds the pair table, checks ranges, computes the stability numbers and (with
  // options.auto_dt_steps_per_contact) chooses dt. Throws ModelError if dt exceeds the
  // stability limit; adds a warning below 20 steps per contact.
  void finalize(double impact_speed = 1.0);
  const PairTable& pairs() const { return pairs_; }
  const StabilityInfo& stability() const { return stability_; }
  // The step finalize() chooses for `steps_per_contact` (the shortest contact time / this,
  // at most half the critical step, rounded down to two significant digits).
  double autoTimeStep(double steps_per_contact) const;
  // Changes dt between steps (a stage with its own steps per contact); the state at the end
  // of a step is synchronised (x, v and forces at one time), so the next step simply uses
  // the new dt. Refused above the stability limit unless allow_unstable.
  void setTimeStep(double dt);
  bool finalized() const { return finalized_; }
  bool hasPolyhedra() const { return has_poly_; }

  // Derived when finalized, read by the step:
  // how far beyond touching a pair still interacts: the largest cohesion distance (m)
  double cohesionReach() const { return cohesion_reach_m_; }
  // the energy one cohesive contact point can release, fc dc / 2 + fc^2 / (2 kn) (J)
  double cohesionEnergyPerPoint() const { return cohesion_energy_per_point_J_; }
  // body i's size for the overlap and step-length guards: a sphere's radius, a polyhedron's
  // inradius plus rounding; 1e300 for planes and thin walls (m)
  double bodySize(int i) const { return body_size_m_[i]; }
  // the energy guard's slack unit, the sum over particles of m |g| size (J)
  double energyScale() const { return energy_scale_J_; }
  // body indices of the planes (half-spaces), tested against every particle
  const std::vector<int>& planes() const { return planes_; }

 private:
  void deriveStepConstants();
  PairTable pairs_;
  StabilityInfo stability_;
  bool finalized_ = false;
  bool has_poly_ = false;
  double cohesion_reach_m_ = 0;
  double cohesion_energy_per_point_J_ = 0;
  double energy_scale_J_ = 0;
  std::vector<double> body_size_m_;
  std::vector<int> planes_;
};

}  // namespace facet
