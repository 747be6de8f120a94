// The simulator: one step of facet reads as its stages (see Simulator::step).
#pragma once
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "collision/contact.h"
#include "core/model.h"
#include "core/state.h"

namespace facet {

class CollisionWorld;

// Thrown when the state blows up; the message says which body, when and why.
struct BlowUpError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Wall-clock seconds spent in each stage, summed over the steps since the last reset.
struct StageTimes {
  double broadphase = 0;   // Bullet: poses to the world, AABB tree, candidate pairs
  double narrowphase = 0;  // prefilter, sphere closed forms, Bullet GJK directions
  double manifold = 0;     // exact polyhedral manifolds and patches
  double forces = 0;       // contact laws, history
  double integration = 0;  // kicks, drift, walls, guards
  long steps = 0;
  double detection() const { return broadphase + narrowphase + manifold; }
  double total() const { return detection() + forces + integration; }
};

class Simulator {
 public:
  // `model` must be finalized and outlive the simulator. Bodies start at their x0, q0 at rest.
  explicit Simulator(const Model& model);
  ~Simulator();

  const Model& model() const { return model_; }
  State& state() { return state_; }
  const State& state() const { return state_; }

  // Sets the world angular velocity of body i (rad/s), i.e. its angular momentum.
  void setAngularVelocity(int i, const Vec3& w);
  void setPose(int i, const Vec3& x, const Quat& q);

  // Puts body i into the simulation at a pose and velocity (a particle poured in); its energy
  // is added to the energy guard's budget.
  void activate(int i, const Vec3& x, const Quat& q, const Vec3& v = Vec3::Zero(),
                const Vec3& w = Vec3::Zero());
  // Takes body i out (a discharged particle, or an opened gate); a particle is parked far
  // away at rest and its energy leaves the budget.
  void deactivate(int i);
  bool active(int i) const { return state_.active[i] != 0; }
  // Replaces the whole state (a reloaded snapshot). With the forces of that state (s.f and
  // s.tau, as a step leaves them) the run continues as the saved one would; without, they are
  // recomputed at the next step.
  void restore(const State& s);

  void step();
  void run(double duration);  // steps until state().time advances by `duration` (s)

  // Contacts found in the last step: pairs index ranges of points.
  const std::vector<ContactPair>& contactPairs() const { return pairs_; }
  const std::vector<ContactPoint>& contactPoints() const { return points_; }
  // Detection only (no forces, no motion), for tests and benchmarks.
  void detect();

  const StageTimes& times() const { return times_; }
  void resetTimes() { times_ = StageTimes{}; }
  void setTiming(bool on) { timing_ = on; }

  double kineticEnergy() const;    // translational + rotational, dynamic bodies (J)
  double potentialEnergy() const;  // gravity, relative to the origin (J)
  // Total normal force on body i from the last step's contacts (N), for tests.
  Vec3 contactForce(int i) const { return last_contact_force_[i]; }
  Vec3 contactTorque(int i) const { return last_contact_torque_[i]; }
  // Size used by the overlap guard (m).
  double bodySize(int i) const;

 private:
  void moveWalls(double t);
  void halfKick();
  void drift();
  void contactForces();
  void bodyForces();
  void checkGuards();
  void checkStepLength() const;
  bool moves(size_t i) const {
    return model_.bodies[i].kind == BodyKind::Dynamic && state_.active[i];
  }
  double bodyEnergy(int i) const;
  void initEnergy();  // the energy guard's reference: the current energy  // kinetic +
                      // gravitational potential of body i (J)
  const PosedPolyhedron& posed(int i);
  void detectPair(int a, int b, const Vec3* dir);

  const Model& model_;
  State state_;
  std::unique_ptr<CollisionWorld> collision_;
  std::vector<std::pair<int, int>> candidates_;
  std::vector<Vec3> directions_;
  // Contact direction of each rounded polyhedron pair in contact last step (a -> b): the
  // exact manifold is right for any direction, so last step's normal spares a GJK call.
  std::unordered_map<uint64_t, Vec3> last_normal_, next_normal_;
  std::vector<ContactPair> pairs_;
  std::vector<ContactPoint> points_;
  std::vector<PosedPolyhedron> posed_;
  std::vector<int64_t> posed_stamp_;
  std::vector<int> planes_;
  std::vector<double> size_;
  std::vector<Vec3> last_contact_force_, last_contact_torque_;
  std::vector<Vec3> f_prev_, tau_prev_;  // forces of the previous step, for the velocity predictor
  std::vector<Vec3> v_pred_, w_pred_;    // velocities at t + dt used by the contact laws
  std::vector<double> iyy_;              // 2D: moment of inertia about the y axis (kg m^2)
  StageTimes times_;
  bool timing_ = true;
  double extra_ = 0;    // cohesion reach (m)
  double energy0_ = 0;  // mechanical energy at the first step (J)
  bool energy_init_ = false;
  double energy_scale_ = 0;  // sum of m |g| size: the slack unit of the energy guard (J)
  double cohesion_energy_per_point_ = 0;  // energy a cohesive contact point can release (J)
  int64_t detect_stamp_ = 0;
};

}  // namespace facet
