// Saved states in facet's own text format (reloaded to start a later stage: fill once,
// discharge many times): the State written out, to 17 digits, so a reloaded run continues
// bit for bit. Written through a temporary file and a rename: complete or absent.
#pragma once
#include <string>

#include "core/model.h"
#include "core/state.h"

namespace facet {

struct SnapshotInfo {
  std::string scene;           // the scene's name
  uint64_t particles = 0;      // read: particleFingerprint of the model it was written for
  std::string stage_done;      // the last stage completed ("" = none)
  double open_time = -1;       // when the gate was opened (s), -1 = closed
  int discharged = 0;          // particles out so far
  double discharged_mass = 0;  // (kg)
};

// Every field of the state (version 3 of the format: 2 and the particles' fingerprint).
void writeSnapshot(const std::string& path, const Model& model, const State& state,
                   const SnapshotInfo& info);
// Reads a snapshot for `model`: a complete State (a version-1 file's missing spins, 2D
// inertia and energy books derived). Throws std::runtime_error naming the file and line for
// a malformed file, a folder, or a snapshot of other particles (another body count or a
// fingerprint that differs; versions 1 and 2 have no fingerprint).
State readSnapshot(const std::string& path, const Model& model, SnapshotInfo& info);

}  // namespace facet
