// Everything the step computes and can rebuild from the model and the state: the collision
// world, this step's contact list, posed polyhedra, the predicted velocities and the
// contact forces of the last step. What it keeps from step to step (travels, skipped pairs,
// edge shortlists) decides only how much work a step does, never what it computes: a fresh
// workspace on the same state gives the same bits (see core/state.h).
#pragma once
#include <memory>
#include <utility>
#include <vector>

#include "collision/contact.h"
#include "collision/exact_manifold.h"
#include "core/profile.h"
#include "core/state.h"
#include "core/thread_tuner.h"
#include "geometry/overlap.h"
#include "geometry/types.h"

namespace facet {

class CollisionWorld;
class Model;

struct Workspace {
  Workspace(const Model& model);
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  // Body i's polyhedron posed at its state pose, computed once per collide stage (once for
  // static walls).
  const PosedPolyhedron& posed(const Model& model, const State& state, int i);

  double skin;  // the Verlet list's (m), 0: none (Options::broadphase_skin, auto resolved)
  std::unique_ptr<CollisionWorld> collision;
  std::vector<std::pair<int, int>> candidates;  // broadphase pairs (a < b)
  std::vector<uint8_t> list_active;  // a Verlet list's (broadphase_skin): State::active then
  // Rounded polyhedron pairs close enough for a manifold, in candidate order (so by key),
  // with their contact directions (a -> b); `skipped` ones cannot touch yet (below).
  struct PolyPair {
    int a, b;
    Vec3 direction;
    bool skipped;
  };
  std::vector<PolyPair> polyhedron_pairs;
  std::vector<int> manifold_todo;                // indices of those not skipped
  std::vector<std::pair<int, int>> plane_pairs;  // (body, plane) within reach of a plane
  std::vector<double> gaps;                      // the gap each found (m), see below
  std::vector<PairDirection> next_normal;        // becomes State::contact_normal
  std::vector<SpringEntry> next_springs;         // becomes State::history
  std::vector<SpringEntry> spring_scratch;       // its merge's buffer
  // Pairs that cannot touch yet. travel[i] (m) bounds how far any point of body i has moved
  // since the workspace was made (summed from the poses at each collide stage, kept in
  // travel_x, travel_q); a pair measured apart by a gap g when the two travels summed to T
  // is skipped while they sum to less than T + g (skip_until, sorted by historyKey(a, b, 0)).
  std::vector<double> travel;
  std::vector<Vec3> travel_x;
  std::vector<Quat> travel_q;
  std::vector<std::pair<uint64_t, double>> skip_until, next_skip_until;
  // Edge shortlists (collision/exact_manifold.h) of the pairs close last step, sorted by key:
  // valid while the two travels sum to less than `until`; their edge pairs in the pool.
  struct Shortlist {
    uint64_t key;
    double until;
    int first, count;
  };
  std::vector<Shortlist> shortlists, next_shortlists;
  std::vector<uint32_t> shortlist_pool, next_shortlist_pool;
  std::vector<int> reuse_of;               // per polyhedron pair: its shortlist, or -1
  std::vector<EdgeShortlist> fresh_lists;  // per polyhedron pair: the one made this step
  bool skip_separated = true;              // false: every pair gets its manifold (the baseline)
  std::vector<ContactPair> pairs;          // this step's contacts ...
  std::vector<ContactPoint> points;        // ... and their points
  std::vector<Overlap> overlaps;           // ... and the volume law's overlaps
  std::vector<std::pair<Vec3, double>> mesh_planes;  // (outward normal, offset): see ContactPair
  std::vector<PosedPolyhedron> posed_cache;          // (nbody)
  std::vector<int64_t> posed_stamp;                  // (nbody) collide count it was posed at
  int64_t collide_count = 0;
  std::vector<Vec3> contact_force;      // (nbody x 3) total contact force of the last step (N)
  std::vector<Vec3> contact_torque;     // (nbody x 3) and its torque about the com (N m)
  std::vector<Vec3> v_pred, w_pred;     // (nbody x 3) velocities at t + dt for the laws
  std::vector<double> point_repulsion;  // per contact point of one pair (N), scratch
  // Per contact pair of the last step: the normal force summed over its points (net, N) and
  // the magnitude of its tangential force (N), for the contact network's output.
  std::vector<double> pair_normal_force, pair_tangential_force;
  CollideCounts counts;  // summed over the steps, for the benchmarks
  // The parallel loops (core/parallel.h): thread count, and each block's own lists, a cache
  // line apiece: two threads appending to lists whose ends share a line would pass that line
  // between the cores on every append (measured: 40 % more CPU in the manifold on two threads).
  int threads = 1;
  // The poses' and the plates' loops: on one thread for spheres and discs (nothing to pose,
  // and a closed form a plate contact; measured slower on two: 0.091 against 0.082 ms a step
  // in facet bench spheres).
  int pose_threads = 1;
  bool pose_parallel = false;  // the scene has polyhedra to pose
  // Sets the thread count of the next step's loops.
  void useThreads(int t) {
    threads = t;
    pose_threads = pose_parallel ? t : 1;
  }
  // Chooses that count step by step, when the model asks for more than one thread.
  ThreadTuner tuner;
  struct alignas(64) BlockLists {
    std::vector<ContactPoint> points;
    std::vector<ContactPair> pairs;
    std::vector<Overlap> overlaps;
  };
  std::vector<BlockLists> blocks;
  // The items per block of each parallel loop (forBlocks balances them).
  std::vector<double> manifold_share, plane_share, pose_share;
};

}  // namespace facet
