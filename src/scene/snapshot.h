// Saved states: facet's own text format (reloaded to start a later stage: fill once,
// discharge many times) and VTK PolyData for ParaView. Both are written through a temporary
// file and a rename, so a file is complete or absent.
#pragma once
#include <string>

#include "core/files.h"
#include "core/state.h"

namespace facet {

class Simulator;

struct SnapshotInfo {
  std::string scene;           // the scene's name
  std::string stage_done;      // the last stage completed ("" = none)
  double open_time = -1;       // when the gate was opened (s), -1 = closed
  int discharged = 0;          // particles out so far
  double discharged_mass = 0;  // (kg)
};

// Positions, orientations, velocities, angular momenta, the active flags and the contact
// springs, to 17 digits: a reloaded run continues bit for bit.
void writeSnapshot(const std::string& path, const Simulator& sim, const SnapshotInfo& info);
// Reads a snapshot for a model of `bodies` bodies; throws std::runtime_error naming the file
// and line for a malformed file or another scene's snapshot.
State readSnapshot(const std::string& path, std::size_t bodies, SnapshotInfo& info);

// The active particles as polygons (each core face; rounded particles drawn by their core),
// with cell data: body index, particle set, speed (m/s).
void writeVtk(const std::string& path, const Simulator& sim, const std::vector<int>& set_of);

}  // namespace facet
