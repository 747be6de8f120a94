// The facet command line (CLI11): options parsed into each command's arguments
// (cli/commands.h); no physics here.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli/commands.h"
#include "facet_git_commit.h"

namespace {

// --set KEY=VALUE, any number of times, one value each, in order.
void addSets(CLI::App* c, std::vector<std::string>& sets) {
  c->add_option("--set", sets,
                "override a scene key (repeatable), e.g. --set hopper.orifice=0.1 "
                "(values in the scene file's units: SI, angles in degrees)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

// A number above `min` (or at least it): the error says what was expected, e.g.
// "--density: '-1': expected a density in kg/m^3 above 0".
CLI::Validator above(double min, const std::string& what, bool or_equal = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double x = 0;
        const bool ok = CLI::detail::lexical_cast(text, x) && std::isfinite(x) &&
                        (or_equal ? x >= min : x > min);
        if (ok) return {};
        char bound[32];
        std::snprintf(bound, sizeof bound, "%g", min);
        return "'" + text + "': expected " + what + (or_equal ? " of at least " : " above ") +
               bound;
      },
      "");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace facet::cli;
  CLI::App app{
      "facet: DEM of real-shaped particles (dice, spheres) in hoppers.\n"
      "Units: SI (m, kg, s, N) everywhere; angles in degrees in scene files.",
      "facet"};
  app.set_version_flag("--version", std::string("facet ") + FACET_VERSION + " (git commit " +
                                        FACET_GIT_COMMIT + ")");
  app.require_subcommand(1);
  app.footer("facet COMMAND --help lists a command's options.");

  RunArgs ra;
  CLI::App* run = app.add_subcommand("run",
                                     "run a scene's stages (fill, settle, open, discharge "
                                     "or run), writing its outputs");
  run->add_option("scene", ra.scene, "the scene file (TOML)")->required()->type_name("SCENE.toml");
  run->add_option("--out", ra.out, "output folder (default: out/<scene name>)")->type_name("DIR");
  addSets(run, ra.sets);
  run->add_option("--from", ra.from, "start from a snapshot, skipping the stages it completed")
      ->type_name("SNAPSHOT.facet");
  run->add_option("--threads", ra.threads, "threads (0: every core; default: the scene's)")
      ->check(CLI::Range(0, 1024))
      ->type_name("N");
  run->add_flag("--quiet", ra.quiet, "no progress lines (failures are still reported)");
  CLI::Option* replace =
      run->add_flag("--replace", ra.replace, "replace the outputs of an earlier run in the folder");
  run->add_flag("--resume", ra.resume,
                "continue the interrupted run whose checkpoint is in the --out folder")
      ->excludes(replace)
      ->excludes("--from");

  RunArgs ca;
  CLI::App* check = app.add_subcommand(
      "check", "validate a scene and print what it would do (time step, limits, stages)");
  check->add_option("scene", ca.scene, "the scene file (TOML)")
      ->required()
      ->type_name("SCENE.toml");
  addSets(check, ca.sets);
  check->add_option("--threads", ca.threads, "threads (0: every core)")
      ->check(CLI::Range(0, 1024))
      ->type_name("N");

#ifdef FACET_HAVE_RENDER
  RenderArgs rd;
  CLI::App* render = app.add_subcommand(
      "render", "PNG frames, a movie or a side-by-side with a photo, from snapshots");
  render->add_option("scene", rd.scene, "the scene file (TOML) the snapshots are of")
      ->required()
      ->type_name("SCENE.toml");
  render->add_option("--from", rd.from, "a snapshot to draw (repeatable)")
      ->type_name("SNAPSHOT.facet")
      ->allow_extra_args(false);
  render->add_option("--snapshots", rd.snapshots, "draw every snapshot in a folder, in name order")
      ->type_name("DIR");
  render->add_option("--out", rd.out, "folder for the frames")
      ->capture_default_str()
      ->type_name("DIR");
  addSets(render, rd.sets);
  render->add_option("--camera", rd.camera, "camera: front, orifice or perspective")
      ->check(CLI::IsMember({"front", "orifice", "perspective"}));
  render->add_option("--color", rd.color, "colour by kind or by speed")
      ->check(CLI::IsMember({"kind", "speed"}));
  render->add_option("--speed-max", rd.speed_max, "speed at the top of the colour scale (m/s)")
      ->type_name("V")
      ->check(above(0, "a speed in m/s"));
  render->add_option("--size", rd.size, "frame size in pixels, even, 16 to 8192 (e.g. 1280x720)")
      ->type_name("WxH");
  render->add_option("--movie", rd.movie, "also write an H.264 movie")->type_name("FILE.mp4");
  render->add_option("--fps", rd.fps, "the movie's frames per second")
      ->capture_default_str()
      ->type_name("F")
      ->check(above(0, "frames per second"));
  render->add_option("--compare", rd.photos, "a photo to set a frame beside (repeatable)")
      ->type_name("PHOTO.png")
      ->allow_extra_args(false);
  render->add_option("--at", rd.at, "the simulated time of each photo (s)")
      ->type_name("T")
      ->allow_extra_args(false);
  render->add_option("--photo-points", rd.photo_points, "two reference points in the photo (px)")
      ->type_name("x1,y1,x2,y2");
  render->add_option("--world-points", rd.world_points, "the same two points in the scene (m)")
      ->type_name("x1,z1,x2,z2");
#endif

  CLI::App* bench = app.add_subcommand("bench", "benchmarks: they print their figures");
  bench->require_subcommand(1);
  bench->add_subcommand("heap",
                        "time per step of a settled heap of 322 mixed rounded dice, by "
                        "stage");
  bench->add_subcommand("spheres",
                        "the same for 322 spheres in the 45 x 2.5 cm slice at dt = 1e-5 s");
  bench->add_subcommand("hull", "convex hulls of tessellations from 8 to 100 000 points");
  bench->add_subcommand("overlap",
                        "the exact overlap of two sharp dice (the volume law): the first "
                        "implementation against the prefiltered one, us per pair");
  BenchHopperArgs bh;
  CLI::App* hopper = bench->add_subcommand(
      "hopper",
      "the full 60-degree slice hopper of 322 dice by stage, then the manifold methods "
      "on its settled packing, with the speedup and peak memory");
  hopper->add_option("--scene", bh.scene, "the scene")
      ->capture_default_str()
      ->type_name("SCENE.toml");
  addSets(hopper, bh.sets);
  hopper->add_option("--from", bh.from, "a settled packing (skips the whole-scene run)")
      ->type_name("SETTLED.facet");
  hopper->add_option("--compare", bh.compare, "simulated discharge per method (s)")
      ->capture_default_str()
      ->check(above(0, "a duration in s"))
      ->type_name("S");
  BenchDiscsArgs bd;
  CLI::App* discs = bench->add_subcommand(
      "discs",
      "the 2D disc path: the 3100-disc hopper of study 3 by stage, per step and per disc-step");
  discs->add_option("--scene", bd.scene, "the scene (2D)")
      ->capture_default_str()
      ->type_name("SCENE.toml");
  addSets(discs, bd.sets);
  discs->add_option("--discharge", bd.discharge, "simulated discharge timed (s)")
      ->capture_default_str()
      ->check(above(0, "a duration in s"))
      ->type_name("S");
  BenchMeshArgs bm;
  CLI::App* mesh = bench->add_subcommand(
      "mesh",
      "spheres in the conical mesh hopper of study 4: the Verlet list against the broadphase "
      "every step, on the same state (by default --set material.particle.shear_modulus=1e7)");
  mesh->add_option("--scene", bm.scene, "the scene")
      ->capture_default_str()
      ->type_name("SCENE.toml");
  addSets(mesh, bm.sets);
  mesh->add_option("--pour", bm.pour, "simulated pouring before the timing (s)")
      ->capture_default_str()
      ->check(above(0, "a duration in s"))
      ->type_name("S");
  mesh->add_option("--steps", bm.steps, "steps timed per method")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000))
      ->type_name("N");
  mesh->add_option("--skin", bm.skin, "the Verlet list's skin (m)")
      ->capture_default_str()
      ->check(above(0, "a length in m"))
      ->type_name("M");
  BenchBaselineArgs bb;
  CLI::App* baseline = bench->add_subcommand(
      "baseline",
      "Bullet's own impulse solver against facet, on a calibration scene or a "
      "settled hopper");
  baseline->add_option("scene", bb.scene, "the scene file")->required()->type_name("SCENE.toml");
  baseline
      ->add_option("--dt", bb.dts,
                   "Bullet's time step (s; repeatable; default 1/60, 1/240, "
                   "1e-3, 1e-4)")
      ->type_name("S")
      ->allow_extra_args(false);
  addSets(baseline, bb.sets);
  baseline->add_option("--from", bb.from, "a settled pile in a hopper: compare its discharge")
      ->type_name("SETTLED.facet");
  baseline->add_option("--rest", bb.rest, "with --from: time to let Bullet's pile rest (s)")
      ->capture_default_str()
      ->check(above(0, "a duration in s"))
      ->type_name("S");
#ifdef FACET_HAVE_RENDER
  std::string benchScene = "scenes/slice_hopper_60_dice.toml";
  int frames = 30;
  CLI::App* brender = bench->add_subcommand("render", "frames per second at 1280x720 for 322 dice");
  brender->add_option("--scene", benchScene, "the scene")
      ->capture_default_str()
      ->type_name("SCENE.toml");
  brender->add_option("--frames", frames, "frames to time")
      ->capture_default_str()
      ->check(above(1, "a frame count", true))
      ->type_name("N");
#endif

  std::string shapesDir = "shapes";
  CLI::App* shapes = app.add_subcommand("shapes", "regenerate the shape library");
  shapes->add_option("--out", shapesDir, "the library's folder")
      ->capture_default_str()
      ->type_name("DIR");

  InfoArgs ia;
  CLI::App* info =
      app.add_subcommand("info", "a shape's volume, mass, principal moments and size (SI units)");
  info->add_option("shape", ia.file, "a mesh file (OBJ, STL, PLY, OFF, ...), sphere or disc")
      ->required()
      ->type_name("FILE|sphere|disc");
  info->add_option("--scale", ia.scale, "file units to metres (0.001 for a file in mm)")
      ->capture_default_str()
      ->check(above(0, "a scale from file units to metres"));
  info->add_option("--rounding", ia.rounding, "rounding radius (m; default: the file's own)")
      ->check(above(0, "a rounding radius in m", true))
      ->type_name("R");
  info->add_option("--volume", ia.volume, "size it to this volume (m^3)")
      ->check(above(0, "a volume in m^3"))
      ->type_name("V");
  info->add_option("--edge", ia.edge, "size it to this edge length (m)")
      ->check(above(0, "an edge length in m"))
      ->type_name("L");
  info->add_option("--diameter", ia.diameter, "size it to this equivalent diameter (m)")
      ->check(above(0, "a diameter in m"))
      ->type_name("D");
  info->add_option("--size-scale", ia.size_scale, "scale it by this factor")
      ->check(above(0, "a scale factor"))
      ->type_name("F");
  info->add_option("--thickness", ia.thickness, "a disc's thickness (m)")
      ->check(above(0, "a thickness in m"))
      ->type_name("T");
  info->add_option("--density", ia.density, "density (kg/m^3)")
      ->capture_default_str()
      ->check(above(0, "a density in kg/m^3"))
      ->type_name("RHO");

  if (argc < 2) {
    std::cerr << app.help() << "facet: error: no command given\n";
    return 2;
  }
  std::string names;
  bool known = false;
  for (const CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + c->get_name();
    known = known || c->get_name() == argv[1];
  }
  if (argv[1][0] != '-' && !known) {
    std::cerr << "facet: error: unknown command '" << argv[1] << "' (expected " << names
              << "; facet --help lists them)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a usage error names the option and exits 2.
    if (e.get_exit_code() != 0) {
      std::cerr << "facet: error: " << e.what() << "\n";
      std::string where = "facet";
      for (const CLI::App* c = &app; !c->get_subcommands().empty();) {
        c = c->get_subcommands().front();
        where += " " + c->get_name();
      }
      std::cerr << "(" << where << " --help lists the options)\n";
      return 2;
    }
    return app.exit(e);
  }
  const CLI::App* cmd = app.get_subcommands().front();
  const std::string name = cmd->get_name();
  try {
    if (name == "run") return facet::cli::run(ra);
    if (name == "check") return facet::cli::check(ca);
#ifdef FACET_HAVE_RENDER
    if (name == "render") return facet::cli::render(rd);
#endif
    if (name == "bench") {
      const std::string which = cmd->get_subcommands().front()->get_name();
      if (which == "hopper") return benchHopper(bh);
      if (which == "baseline") return benchBaseline(bb);
      if (which == "discs") return benchDiscs(bd);
      if (which == "mesh") return benchMesh(bm);
      if (which == "hull") return benchHull();
      if (which == "overlap") return benchOverlap();
#ifdef FACET_HAVE_RENDER
      if (which == "render") return benchRender(benchScene, frames);
#endif
      return benchSteps(which);
    }
    if (name == "shapes") return facet::cli::shapes(shapesDir);
    if (name == "info") return facet::cli::info(ia);
  } catch (const std::exception& e) {
    std::cerr << "facet " << name << ": error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
