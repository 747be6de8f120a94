// libFuzzer target: the snapshot reader, for the model of the one-die drop scene.
#include <cstdint>
#include <exception>

#include "fuzz_common.h"
#include "io/snapshot.h"
#include "scene/scene.h"

namespace {

const facet::BuiltScene& dropModel() {
  static facet::BuiltScene b = [] {
    facet::BuiltScene out;
    facet::buildScene(facet::loadScene(FACET_SOURCE_DIR "/scenes/calibration_drop_d6.toml"), out);
    return out;
  }();
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const facet::BuiltScene& b = dropModel();
  const std::string path = facet::fuzz::inputFile(data, size, ".facet");
  try {
    facet::SnapshotInfo info;
    (void)facet::readSnapshot(path, b.model, info);
  } catch (const std::exception&) {
  }
  return 0;
}
