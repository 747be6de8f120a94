// The mutable state of a simulation: everything that evolves from step to step. Restoring a
// run is an assignment of a State, and a snapshot is a State written out (io/snapshot.h).
// Caches that can be rebuilt from it live in core/workspace.h. Arrays are indexed by body
// (nbody entries each).
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/types.h"

namespace facet {

// Springs carried from step to step for one contact (keyed by pair and feature).
struct SpringHistory {
  Vec3 tangential = Vec3::Zero();  // tangential spring elongation (m), in the tangent plane
  Vec3 rolling = Vec3::Zero();     // angular spring (rad): rolling, in the tangent plane
                                   // (spheres); twisting, along the normal (polyhedra)
  int64_t last_step = -1;          // step at which the contact last existed
};

struct SpringEntry {
  uint64_t key = 0;  // historyKey(a, b, feature)
  SpringHistory spring;
};

struct PairDirection {
  uint64_t key = 0;  // historyKey(a, b, 0)
  Vec3 normal = Vec3::Zero();
};

struct State {
  double time = 0;  // (s)
  int64_t step = 0;
  std::vector<Vec3> x;    // (nbody x 3) centre of mass (m)
  std::vector<Quat> q;    // (nbody) orientation, body -> world
  std::vector<Vec3> v;    // (nbody x 3) velocity (m/s)
  std::vector<Vec3> L;    // (nbody x 3) angular momentum about the com, world frame (kg m^2/s)
  std::vector<Vec3> w;    // (nbody x 3) angular velocity, world frame (rad/s)
  std::vector<Vec3> f;    // (nbody x 3) force on the body at `time` (N)
  std::vector<Vec3> tau;  // (nbody x 3) torque about the com at `time` (N m)
  // True when f and tau are the forces at this state (after a step, or a snapshot that saved
  // them); false for a fresh state: the next step computes them first.
  bool forces_current = false;
  // (nbody) 2D mode: the moment of inertia about y (kg m^2), fixed when the body is placed
  // (rotation about y leaves it unchanged; recomputing it from a later q would differ in the
  // last bits).
  std::vector<double> inertia_y;
  // (nbody) 1 = in the simulation. A particle not yet poured in or already discharged, or a
  // gate that has been opened, is 0: parked, never detected, not integrated.
  std::vector<uint8_t> active;
  // Contact springs keyed by (body a, body b, feature), sorted by key, one entry a key. Each
  // step writes the table anew from the contacts it has (read from last step's in one pass,
  // mostly in key order): a pair that separated drops out.
  std::vector<SpringEntry> history;
  // Contact direction (unit, a -> b) of each rounded polyhedron pair that was close last
  // step, keyed by historyKey(a, b, 0) and sorted by key: the exact manifold is right for
  // any direction, so last step's normal spares a GJK call.
  std::vector<PairDirection> contact_normal;
  // The energy guard's books: the mechanical energy when forces were first computed, the
  // work moving walls have done on the particles, and the energy of particles inserted
  // since (J).
  double energy_reference = 0;
  double wall_work = 0;
  double energy_added = 0;
};

// a, b < 2^21 bodies; feature: 22 bits (see collision/contact.h).
inline uint64_t historyKey(int a, int b, uint32_t feature) {
  return (static_cast<uint64_t>(a) << 43) | (static_cast<uint64_t>(b) << 22) |
         (feature & 0x3FFFFFu);
}

// FNV-1a hash of the evolving state: time, step, positions, orientations, velocities,
// angular momenta, active flags and the springs (in key order). Bit-for-bit equal states
// hash equal; the pinned-hash test (tests/test_state_hash.cpp) keeps physics from changing
// unnoticed.
uint64_t stateHash(const State& s);
// What the particles are, in body order: each dynamic body's shape (type, volume, rounding,
// corner count) and mass, rounded to 9 digits so that a rebuilt hull's round-off does not
// count. A snapshot carries it and is refused by a scene whose particles differ.
uint64_t particleFingerprint(const class Model& model);

}  // namespace facet
