// `facet render` (frames, movies and photo comparisons from saved snapshots) and
// `facet bench render`. Built only with the renderer (FACET_RENDER).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "compare.h"
#include "core/simulator.h"
#include "io/snapshot.h"
#include "movie.h"
#include "renderer.h"
#include "run/runner.h"

namespace facet::cli {
namespace {

// --size WxH: two whole numbers and nothing else, each even and from 16 to 8192 px.
void parseSize(const std::string& v, int* width, int* height) {
  const auto bad = [&](const std::string& why) {
    return std::runtime_error("--size " + v + ": " + why);
  };
  const size_t x = v.find('x');
  const std::string ws = v.substr(0, x), hs = x == std::string::npos ? "" : v.substr(x + 1);
  const auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 5 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  if (x == std::string::npos || !digits(ws) || !digits(hs))
    throw bad("expected WIDTHxHEIGHT in pixels, e.g. 1280x720");
  *width = std::stoi(ws);
  *height = std::stoi(hs);
  for (int n : {*width, *height})
    if (n < 16 || n > 8192 || n % 2)
      throw bad("expected even sizes from 16 to 8192 px (the movie's H.264 needs even sizes)");
}

}  // namespace

int render(int argc, char** argv) {
  std::string scenePath, out = "out/render", snapDir, movie, photoPts, worldPts;
  std::vector<std::string> photos;
  std::vector<double> ats;
  std::vector<std::string> sets, snaps;
  std::string camera, color;
  double fps = 25, speedMax = -1;
  int width = -1, height = -1;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs " + what);
      return std::string(argv[++i]);
    };
    if (a == "--set")
      sets.push_back(value("KEY=VALUE"));
    else if (a == "--from")
      snaps.push_back(value("a snapshot (.facet)"));
    else if (a == "--snapshots")
      snapDir = value("a folder of snapshots");
    else if (a == "--out")
      out = value("a folder");
    else if (a == "--camera")
      camera = value("front, orifice or perspective");
    else if (a == "--color")
      color = value("kind or speed");
    else if (a == "--speed-max")
      speedMax = parseNumber(a, value("a speed in m/s"), "a speed in m/s");
    else if (a == "--size") {
      const std::string v = value("WxH");
      parseSize(v, &width, &height);
    } else if (a == "--movie")
      movie = value("an .mp4 file");
    else if (a == "--fps")
      fps = parseNumber(a, value("frames per second"), "frames per second");
    else if (a == "--compare")
      photos.push_back(value("a PNG photo"));
    else if (a == "--at")
      ats.push_back(parseNumber(a, value("a time in s"), "a time in s"));
    else if (a == "--photo-points")
      photoPts = value("x1,y1,x2,y2 (px)");
    else if (a == "--world-points")
      worldPts = value("x1,z1,x2,z2 (m)");
    else if (!a.empty() && a[0] == '-')
      throw std::runtime_error("unknown option '" + a + "'");
    else if (scenePath.empty())
      scenePath = a;
    else
      throw std::runtime_error("one scene at a time");
  }
  if (scenePath.empty())
    throw std::runtime_error(
        "usage: facet render SCENE.toml (--from SNAPSHOT ... | --snapshots DIR) [--out DIR] "
        "[--camera front|orifice|perspective] [--color kind|speed] [--speed-max V] [--size WxH] "
        "[--movie FILE.mp4 --fps F] [--compare PHOTO.png --at T --photo-points x1,y1,x2,y2 "
        "--world-points x1,z1,x2,z2]");
  if (camera.size()) sets.push_back("render.camera=\"" + camera + "\"");
  if (color.size()) sets.push_back("render.color=\"" + color + "\"");
  if (speedMax > 0) sets.push_back("render.speed_max=" + std::to_string(speedMax));
  if (width > 0)
    sets.push_back("render.width=" + std::to_string(width)),
        sets.push_back("render.height=" + std::to_string(height));
  const Scene sc = loadScene(scenePath, sets);
  BuiltScene b;
  buildScene(sc, b);
  if (!snapDir.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(snapDir, ec))
      throw std::runtime_error("--snapshots " + snapDir + ": not a folder");
    const size_t before = snaps.size();
    for (const auto& e : std::filesystem::directory_iterator(snapDir))
      if (e.path().extension() == ".facet") snaps.push_back(e.path().string());
    if (snaps.size() == before)
      throw std::runtime_error("--snapshots " + snapDir +
                               ": the folder holds no snapshot (.facet)");
    std::sort(snaps.begin() + static_cast<long>(before), snaps.end());
  }
  if (snaps.empty()) throw std::runtime_error("no snapshots: give --from FILE or --snapshots DIR");
  std::filesystem::create_directories(out);
  render::Renderer r(sc.render.width, sc.render.height);
  const render::SceneView view = render::sceneView(sc, b);
  const render::Camera cam = render::sceneCamera(sc, b);
  const render::FrameStyle style = render::sceneStyle(sc);

  if (!photos.empty()) {
    // Pairs of --compare PHOTO --at T: each frame nearest T beside its photo.
    if (ats.size() != photos.size() || photoPts.empty() || worldPts.empty())
      throw std::runtime_error(
          "--compare needs an --at T for each photo, --photo-points and --world-points");
    const render::PhotoCalibration cal = render::parseCalibration(photoPts, worldPts);
    std::vector<State> states;
    std::vector<std::string> names;
    for (const std::string& s : snaps) {
      SnapshotInfo info;
      states.push_back(readSnapshot(s, b.model, info));
      names.push_back(s);
    }
    for (size_t k = 0; k < photos.size(); ++k) {
      size_t best = 0;
      for (size_t j = 1; j < states.size(); ++j)
        if (std::abs(states[j].time - ats[k]) < std::abs(states[best].time - ats[k])) best = j;
      const render::Image frame = r.draw(view, states[best], cam, style);
      const render::Image pair =
          render::compareWithPhoto(frame, r, cam, render::readPng(photos[k]), cal);
      const std::string file =
          out + "/compare" + (photos.size() > 1 ? "_" + std::to_string(k) : "") + ".png";
      render::writePng(file, pair);
      std::printf("wrote %s: %s at t = %.4f s beside %s\n", file.c_str(), names[best].c_str(),
                  states[best].time, photos[k].c_str());
    }
    return 0;
  }
  std::unique_ptr<render::MovieWriter> mw;
  if (!movie.empty()) {
    try {
      mw = std::make_unique<render::MovieWriter>(movie, sc.render.width, sc.render.height, fps);
    } catch (const std::exception& e) {
      std::cerr << "facet render: error: " << e.what() << "\n";
    }
  }
  int n = 0;
  for (const std::string& s : snaps) {
    SnapshotInfo info;
    const State st = readSnapshot(s, b.model, info);
    const render::Image img = r.draw(view, st, cam, style);
    const std::string file = out + "/" + std::filesystem::path(s).stem().string() + ".png";
    render::writePng(file, img);
    if (mw) mw->add(img);
    ++n;
  }
  std::printf("wrote %d frames (PNG) into %s/\n", n, out.c_str());
  if (mw) {
    mw->finish();
    std::printf("wrote %s (%d frames at %g frames/s)\n", movie.c_str(), mw->frames(), fps);
  } else if (!movie.empty()) {
    return 1;
  }
  return 0;
}

// Frames per second at 1280 x 720 for the 322 dice of the settled 60-degree scene.
int benchRender(int argc, char** argv) {
  std::string scenePath = "scenes/slice_hopper_60_dice.toml";
  int frames = 30;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scene" && i + 1 < argc)
      scenePath = argv[++i];
    else if (a == "--frames" && i + 1 < argc)
      frames = std::stoi(argv[++i]);
    else
      throw std::runtime_error("unknown option '" + a + "' (expected --scene FILE, --frames N)");
  }
  const Scene sc = loadScene(scenePath, {"render.width=1280", "render.height=720"});
  BuiltScene b;
  buildScene(sc, b);
  // A packed state without simulating: the particles on a grid filling the silo's bottom.
  State st;
  {
    Simulator sim(b.model);
    int k = 0;
    for (int i : b.particles) {
      const double x = -0.2 + 0.022 * (k % 19), z = 0.12 + 0.022 * (k / 19);
      sim.setPose(i, Vec3(x, 0, z), Quat(Eigen::AngleAxisd(0.7 * k, Vec3(1, 2, 3).normalized())));
      ++k;
    }
    st = sim.state();
  }
  render::Renderer r(1280, 720);
  const render::SceneView view = render::sceneView(sc, b);
  const render::Camera cam = render::cameraPreset("front", sc, b, 1280.0 / 720);
  render::FrameStyle style;
  r.draw(view, st, cam, style);  // meshes uploaded, shaders warm
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) r.draw(view, st, cam, style);
  const double draw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const render::Image img = r.draw(view, st, cam, style);
  const auto t1 = std::chrono::steady_clock::now();
  render::writePng("/tmp/facet_bench_render.png", img);
  const double png = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf("facet bench render: %zu particles at 1280x720, %d frames\n", b.particles.size(),
              frames);
  std::printf("  drawing and reading back: %.1f fps (%.1f ms per frame)\n", frames / draw,
              1e3 * draw / frames);
  std::printf("  with PNG encoding: %.1f fps (PNG %.1f ms)\n", 1 / (draw / frames + png),
              1e3 * png);
  return 0;
}

}  // namespace facet::cli
