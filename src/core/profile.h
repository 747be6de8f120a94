// The step's stages, by name, and the wall-clock time spent in each: the profile that
// `facet bench` prints uses these names, which are the names of the functions in
// core/step/ (one file each).
#pragma once
#include <array>
#include <chrono>

namespace facet {

enum class Stage {
  WallMotion,     // prescribed wall poses and velocities at the new time (wall_motion.cpp)
  Kick,           // half kicks: v, L from the forces (kick.cpp)
  Drift,          // positions and orientations over dt (drift.cpp)
  Broadphase,     // Bullet: poses to the collision world, AABB tree, candidate pairs
  Narrowphase,    // prefilter, sphere and plane closed forms, GJK contact directions
  Manifold,       // exact polyhedral manifolds (collide.cpp holds these three)
  ContactForces,  // contact laws, patches, springs (contact_forces.cpp)
  BodyForces,     // gravity (body_forces.cpp)
  Guards,         // step length, finite values, the energy budget (guards.cpp)
  Count
};
constexpr int kStageCount = static_cast<int>(Stage::Count);
const char* stageName(Stage s);

// Seconds per stage, summed over the steps since the last reset.
struct Profile {
  std::array<double, kStageCount> seconds{};  // (s)
  long steps = 0;
  long steps_on_one_thread = 0;  // of a model on more threads, those the tuner ran on one
  double operator[](Stage s) const { return seconds[static_cast<int>(s)]; }
  double detection() const;  // broadphase + narrowphase + manifold (s)
  double total() const;      // every stage (s)
  Profile& operator+=(const Profile& o);
};

// What the collide stage handled, summed over steps (Simulator::counts): the numbers that
// turn the profile's times into costs per pair.
struct CollideCounts {
  long steps = 0;
  long candidate_pairs = 0;  // from the broadphase
  long manifold_pairs = 0;   // rounded polyhedron pairs close enough for a manifold
  long skipped_pairs = 0;    // of those, skipped: they cannot touch yet
  long reused_lists = 0;     // of those computed, with an edge shortlist still valid
  long contact_pairs = 0;    // pairs with contact points (all kinds)
  long contact_points = 0;
};

// Adds the wall time of its scope to one stage of a profile (nothing when `profile` is null).
class StageTimer {
 public:
  StageTimer(Profile* profile, Stage stage) : p_(profile), stage_(stage) {
    if (p_) t0_ = std::chrono::steady_clock::now();
  }
  ~StageTimer() {
    if (p_)
      p_->seconds[static_cast<int>(stage_)] +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  Profile* p_;
  Stage stage_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace facet
