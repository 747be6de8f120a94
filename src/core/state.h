// The mutable state of a simulation: poses, velocities, accumulated forces and the contact
// history. Arrays are indexed by body (nbody entries each).
#pragma once
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "geometry/types.h"

namespace facet {

// Springs carried from step to step for one contact (keyed by pair and feature).
struct SpringHistory {
  Vec3 tangential = Vec3::Zero();  // tangential spring elongation (m), in the tangent plane
  Vec3 rolling = Vec3::Zero();     // rolling spring angle (rad), spheres only
  int64_t last_step = -1;          // step at which the contact last existed
};

struct State {
  double time = 0;  // (s)
  int64_t step = 0;
  std::vector<Vec3> x;    // (nbody x 3) centre of mass (m)
  std::vector<Quat> q;    // (nbody) orientation, body -> world
  std::vector<Vec3> v;    // (nbody x 3) velocity (m/s)
  std::vector<Vec3> L;    // (nbody x 3) angular momentum about the com, world frame (kg m^2/s)
  std::vector<Vec3> w;    // (nbody x 3) angular velocity, world frame (rad/s)
  std::vector<Vec3> f;    // (nbody x 3) force accumulated this step (N)
  std::vector<Vec3> tau;  // (nbody x 3) torque about the com accumulated this step (N m)
  // (nbody) 1 = in the simulation. A particle not yet poured in or already discharged, or a
  // gate that has been opened, is 0: parked, never detected, not integrated.
  std::vector<uint8_t> active;
  // Contact springs keyed by (body a, body b, feature); entries not touched in a step are
  // dropped at its end (the pair separated).
  std::unordered_map<uint64_t, SpringHistory> history;
  double wall_work = 0;     // work done on the particles by moving walls (J)
  double energy_added = 0;  // energy of particles inserted after the start (J)
};

// a, b < 2^21 bodies; feature: 22 bits (see collision/contact.h).
inline uint64_t historyKey(int a, int b, uint32_t feature) {
  return (static_cast<uint64_t>(a) << 43) | (static_cast<uint64_t>(b) << 22) |
         (feature & 0x3FFFFFu);
}

}  // namespace facet
