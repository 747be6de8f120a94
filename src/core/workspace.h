// Everything the step computes and can rebuild from the model and the state: the collision
// world, this step's contact list, posed polyhedra, the predicted velocities and the
// contact forces of the last step. Nothing here carries information from one step to the
// next that the State does not hold (see core/state.h).
#pragma once
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "collision/contact.h"
#include "geometry/types.h"

namespace facet {

class CollisionWorld;
class Model;
struct State;

struct Workspace {
  Workspace(const Model& model);
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  // Body i's polyhedron posed at its state pose, computed once per collide stage (once for
  // static walls).
  const PosedPolyhedron& posed(const Model& model, const State& state, int i);

  std::unique_ptr<CollisionWorld> collision;
  std::vector<std::pair<int, int>> candidates;        // broadphase pairs (a < b)
  std::vector<std::pair<int, int>> polyhedron_pairs;  // for the manifold stage
  std::vector<Vec3> directions;                       // their contact directions (a -> b)
  std::unordered_map<uint64_t, Vec3> next_normal;     // becomes State::contact_normal
  std::vector<ContactPair> pairs;                     // this step's contacts ...
  std::vector<ContactPoint> points;                   // ... and their points
  std::vector<PosedPolyhedron> posed_cache;           // (nbody)
  std::vector<int64_t> posed_stamp;                   // (nbody) collide count it was posed at
  int64_t collide_count = 0;
  std::vector<Vec3> contact_force;      // (nbody x 3) total contact force of the last step (N)
  std::vector<Vec3> contact_torque;     // (nbody x 3) and its torque about the com (N m)
  std::vector<Vec3> v_pred, w_pred;     // (nbody x 3) velocities at t + dt for the laws
  std::vector<double> point_repulsion;  // per contact point of one pair (N), scratch
};

}  // namespace facet
