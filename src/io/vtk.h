// VTK legacy PolyData of the particles, for ParaView: written through a temporary file and
// a rename, so a file is complete or absent.
#pragma once
#include <string>
#include <vector>

#include "core/model.h"
#include "core/state.h"

namespace facet {

// The active particles as polygons (each core face; rounded particles drawn by their core),
// with cell data: body index, particle set, speed (m/s).
void writeVtk(const std::string& path, const Model& model, const State& state,
              const std::vector<int>& set_of);

}  // namespace facet
