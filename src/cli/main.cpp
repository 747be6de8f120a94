// The facet command line: a thin layer over the library, no physics here.
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "cli/commands.h"

namespace {

void usage(std::ostream& o) {
  o << "facet: DEM of real-shaped particles (dice, spheres) in hoppers\n"
       "usage:\n"
       "  facet bench heap      time per step of a settled heap of 322 mixed rounded dice, by "
       "stage\n"
       "  facet bench spheres   the same for 322 spheres in the 45 x 2.5 cm slice at dt = 1e-5 s\n"
       "  facet bench hopper    the full 60-degree slice hopper of 322 dice, by stage, against "
       "the\n"
       "                        same rig with 322 spheres (--set / --baseline-set KEY=VALUE)\n"
       "  facet run SCENE.toml [--out DIR] [--set key=value ...] [--from SNAPSHOT] [--quiet]\n"
       "                        run a scene's stages; outputs in DIR (default out/<scene name>)\n"
       "  facet check SCENE.toml [--set key=value ...]  validate a scene, print what it would do\n"
       "  facet render SCENE.toml (--from SNAP ... | --snapshots DIR) [--out DIR] [--camera C]\n"
       "             [--color kind|speed] [--size WxH] [--movie F.mp4 --fps F]\n"
       "             [--compare PHOTO.png --at T --photo-points x1,y1,x2,y2 --world-points "
       "x1,z1,x2,z2]\n"
       "                        PNG frames, a movie or a side-by-side with a photo from snapshots\n"
       "  facet bench render    frames per second at 1280x720 for 322 dice\n"
       "  facet bench baseline SCENE.toml [--dt S ...] [--from SETTLED.facet [--rest S]]\n"
       "                        Bullet's own impulse solver on a calibration scene, or on a\n"
       "                        settled pile in a hopper and its discharge, against facet\n"
       "  facet shapes [--out DIR]  regenerate the shape library (default shapes/)\n"
       "  facet info FILE|sphere|disc [--scale S] [--rounding R] [--volume V | --edge L |\n"
       "             --diameter D | --size-scale F] [--thickness T] [--density RHO]\n"
       "                        a shape's volume, mass, principal moments and size (SI units)\n";
}

}  // namespace

// OpenMP's threads spin while they wait for the next parallel loop (GNU's default: 300 000
// turns). With two runs side by side on two cores, each on two threads, the spinning halted
// both: t = 0.43 s of the main job after 18 s each, against 0.82 s with 1000 turns (and
// 0.91 s alone at either setting). The runtime reads the setting when it loads, before main,
// so a run that did not choose one itself starts again once with GOMP_SPINCOUNT=1000.
void boundOpenMpSpinning(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  setenv("GOMP_SPINCOUNT", "1000", 1);
  execv("/proc/self/exe", argv);  // returns only if it failed: then run as we are
}

int main(int argc, char** argv) {
  boundOpenMpSpinning(argv);
  if (argc < 2 || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help")) {
    usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "run") return facet::cli::run(argc - 2, argv + 2);
    if (cmd == "check") return facet::cli::check(argc - 2, argv + 2);
#ifdef FACET_HAVE_RENDER
    if (cmd == "render") return facet::cli::render(argc - 2, argv + 2);
    if (cmd == "bench" && argc > 2 && std::string(argv[2]) == "render")
      return facet::cli::benchRender(argc - 3, argv + 3);
#endif
    if (cmd == "bench") return facet::cli::bench(argc - 2, argv + 2);
    if (cmd == "shapes") return facet::cli::shapes(argc - 2, argv + 2);
    if (cmd == "info") return facet::cli::info(argc - 2, argv + 2);
  } catch (const std::exception& e) {
    std::cerr << "facet " << cmd << ": error: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "facet: unknown command '" << cmd << "'\n";
  usage(std::cerr);
  return 2;
}
