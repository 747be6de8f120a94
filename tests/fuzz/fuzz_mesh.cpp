// libFuzzer target: the mesh loader on PLY input (facet's own check reads every PLY before
// assimp does), as a particle (hull, mass properties) and as a wall mesh.
#include <cstdint>
#include <exception>

#include "fuzz_common.h"
#include "geometry/mass_properties.h"
#include "shapes/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = facet::fuzz::inputFile(data, size, ".ply");
  try {
    const facet::MeshShape m = facet::loadMeshShape(path, 1e-3);
    (void)facet::polyhedronMoments(m.hull);
  } catch (const std::exception&) {
  }
  try {
    (void)facet::readTriangleMesh(path, 1e-3, nullptr, false);
  } catch (const std::exception&) {
  }
  return 0;
}
