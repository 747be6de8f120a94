// libFuzzer target: the scene reader (TOML, every table and key, --set overrides) and the
// model it builds, when that is small.
#include <cstdint>
#include <exception>
#include <filesystem>

#include "fuzz_common.h"
#include "scene/scene.h"

namespace {

// The input is written as <dir>/scenes/fuzz.toml beside a link to the shape library, so
// that the seed scenes' "../shapes/..." meshes resolve.
std::string scenePath() {
  static const std::string path = [] {
    namespace fs = std::filesystem;
    const fs::path dir =
        fs::temp_directory_path() / ("facet_fuzz_scene_" + std::to_string(getpid()));
    fs::create_directories(dir / "scenes");
    std::error_code ec;
    fs::create_directory_symlink(FACET_SOURCE_DIR "/shapes", dir / "shapes", ec);
    return (dir / "scenes" / "fuzz.toml").string();
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = facet::fuzz::writeInput(scenePath(), data, size);
  try {
    const facet::Scene sc = facet::loadScene(path);
    long count = 0;
    for (const facet::ParticleSet& p : sc.particles) count += p.count;
    if (count <= 20) {  // building is what a run does first; keep each input fast
      facet::BuiltScene b;
      facet::buildScene(sc, b);
    }
  } catch (const std::exception&) {
  }
  return 0;
}
