// The commands behind the command line (main.cpp parses it with CLI11 into these options).
// Units: SI.
#pragma once
#include <string>
#include <vector>

namespace facet::cli {

// facet run / facet check
struct RunArgs {
  std::string scene, out, from;
  std::vector<std::string> sets;  // --set KEY=VALUE, in order
  int threads = -1;               // -1: the scene's; 0: every core
  bool quiet = false, replace = false, resume = false;
};
int run(const RunArgs& a);
int check(const RunArgs& a);

// facet render (with FACET_RENDER only)
struct RenderArgs {
  std::string scene, out = "out/render", snapshots, movie, photo_points, world_points;
  std::string camera, color, size;
  std::vector<std::string> sets, from, photos;
  std::vector<double> at;  // (s)
  double fps = 25;         // (frames/s)
  double speed_max = -1;   // (m/s) -1: the scene's
};
int render(const RenderArgs& a);
int benchRender(const std::string& scene, int frames);

// facet bench heap | spheres | hull | overlap | hopper | baseline
int benchSteps(const std::string& which);  // heap or spheres
int benchHull();
int benchOverlap();
struct BenchHopperArgs {
  std::string scene = "scenes/slice_hopper_60_dice.toml", from;
  std::vector<std::string> sets;
  double compare = 0.1;  // (s) of discharge per method
};
int benchHopper(const BenchHopperArgs& a);
struct BenchDiscsArgs {
  std::string scene = "scenes/hopper_2d_discs.toml";
  std::vector<std::string> sets;
  double discharge = 1.0;  // (s) of discharge timed
};
int benchDiscs(const BenchDiscsArgs& a);
struct BenchMeshArgs {
  std::string scene = "scenes/cone_hopper_spheres.toml";
  // The modulus study's softest setting (a 4.8 us step: the pour takes seconds, not hours).
  std::vector<std::string> sets = {"material.particle.shear_modulus=1e7"};
  double pour = 0.25;  // (s) of pouring before the timing
  int steps = 3000;    // timed per method
  double skin = 3e-4;  // (m)
};
// Spheres in a mesh hopper: the Verlet list (broadphase_skin) against Bullet every step.
int benchMesh(const BenchMeshArgs& a);
struct BenchBaselineArgs {
  std::string scene, from;
  std::vector<std::string> sets;
  std::vector<double> dts;  // (s)
  double rest = 0.5;        // (s)
};
int benchBaseline(const BenchBaselineArgs& a);

// facet shapes / facet info
int shapes(const std::string& dir);
struct InfoArgs {
  std::string file;
  double scale = 1, rounding = -1, density = 1000, thickness = -1;  // (-), (m), (kg/m^3), (m)
  double volume = -1, edge = -1, diameter = -1, size_scale = -1;    // (m^3), (m), (m), (-)
};
int info(const InfoArgs& a);

}  // namespace facet::cli
