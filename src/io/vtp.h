// ParaView's formats: VTK XML PolyData (.vtp, binary, appended raw) of the particles and of
// the contact network, and the collection (.pvd) that puts each snapshot on the simulated
// clock. Files are written through a temporary name and a rename: complete or absent.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/model.h"
#include "core/state.h"

namespace facet {

// The active particles as polygons (each core face; spheres and discs as 32-triangle balls),
// with cell data per particle, repeated on each of its faces: id (body index), set (particle
// set, -1 none), kind (0 polyhedron, 1 sphere, 2 disc), velocity (m/s), angular_velocity
// (rad/s), speed (m/s), orientation (quaternion w, x, y, z).
void writeParticlesVtp(const std::string& path, const Model& model, const State& state,
                       const std::vector<int>& set_of);

// One pair in contact and the magnitudes of its forces: the normal force summed over its
// points (N; net, with damping and cohesion) and the tangential force (N).
struct PairForce {
  int a = 0, b = 0;
  double normal = 0, tangential = 0;
};

// The contact network: a line between the centres of each pair of particles in contact
// (walls left out), with cell data a, b (body indices), normal_force and tangential_force (N).
void writeContactsVtp(const std::string& path, const State& state, const Model& model,
                      const std::vector<PairForce>& pairs);

// A collection: each (simulated time in s, file relative to the collection's folder).
void writePvd(const std::string& path, const std::vector<std::pair<double, std::string>>& files);

}  // namespace facet
