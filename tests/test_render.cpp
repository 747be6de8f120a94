// The renderer (all names contain "render", so `ctest -R render` runs them): pixel coverage
// against the camera's closed form, the hopper's outline where the projection puts it, a
// frame against a stored image, a movie's frame count (ffprobe), the photo comparison's scale.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "compare.h"
#include "core/simulator.h"
#include "geometry/dice.h"
#include "movie.h"
#include "renderer.h"
#include "scene/scene.h"

using namespace facet;
using namespace facet::render;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {

std::string scratch(const std::string& name) {
  const std::string d = std::string(FACET_SCRATCH_DIR) + "/render";
  std::filesystem::create_directories(d);
  return d + "/" + name;
}

bool isBackground(Rgb c, Rgb bg) {
  return c.r == bg.r && c.g == bg.g && c.b == bg.b;
}

// One cube of edge a (rounding r) at the origin, seen face-on through an orthographic camera.
int cubePixels(double a, double r, int size, double half_height) {
  Model m;
  m.addMaterial(Material{});
  const ConvexPolyhedron core = sharpDie(DieKind::D6, a * a * a);
  const int shape = m.addShape(makePolyhedron(core, r, "d6"));
  m.addParticle(shape, 0);
  m.options.dt = 1e-7;
  m.finalize();
  State st;
  st.x = {Vec3::Zero()};
  st.q = {Quat::Identity()};
  st.v = {Vec3::Zero()};
  st.active = {1};
  SceneView view;
  view.model = &m;
  view.set_of = {0};
  view.set_names = {"d6"};
  Camera cam;
  cam.eye = Vec3(0, -1, 0);
  cam.target = Vec3::Zero();
  cam.half_height = half_height;
  FrameStyle style;
  style.overlay = false;
  Renderer ren(size, size);
  const Image img = ren.draw(view, st, cam, style);
  int n = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) n += !isBackground(img.at(x, y), style.background);
  return n;
}

}  // namespace

TEST_CASE("render: a cube face-on covers (a ppm)^2 pixels, a rounded one its rounded square",
          "[render]") {
  // 400 px over 0.1 m: 4000 px/m; a 5 cm cube is 200 x 200 px.
  const double ppm = 4000, a = 0.05;
  CHECK_THAT(double(cubePixels(a, 0, 400, 0.05)), WithinRel(a * a * ppm * ppm, 0.01));
  // Rounded by r (the core shrunk by r on each side): the silhouette is a square of side a
  // with corners of radius r, area a^2 - (4 - pi) r^2.
  const double r = 0.005;
  const double area = a * a - (4 - kPi) * r * r;
  CHECK_THAT(double(cubePixels(a - 2 * r, r, 400, 0.05)), WithinRel(area * ppm * ppm, 0.01));
}

TEST_CASE("render: the hopper's outline lands where the camera's projection puts it", "[render]") {
  const Scene sc = loadScene(std::string(FACET_SOURCE_DIR) + "/scenes/slice_hopper_60_dice.toml");
  BuiltScene b;
  buildScene(sc, b);
  Simulator sim(b.model);
  for (int i : b.particles) sim.deactivate(i);
  Renderer ren(640, 720);
  const Camera cam = cameraPreset("front", sc, b, 640.0 / 720);
  FrameStyle style;
  style.overlay = false;
  style.plates = false;
  const Image img = ren.draw(sceneView(sc, b), sim.state(), cam, style);
  const double ppm = ren.pixelsPerMetre(cam);
  const double hw = 0.225, t = 0.01, zw = sc.hopper.wedgeHeight();
  // Just inside each wall's surface: wall; just outside it, in the silo: background.
  struct Probe {
    Vec3 p;
    bool wall;
  } probes[] = {
      {{hw + 0.5 * t, 0, 0.4}, true},
      {{hw - 3 / ppm, 0, 0.4}, false},
      {{-hw - 0.5 * t, 0, 0.4}, true},
      {{-hw + 3 / ppm, 0, 0.4}, false},
      {{0.0, 0, -0.5 * t}, true},
      {{0.0, 0, 3 / ppm}, false},  // the gate
      // The +x wedge wall's surface at x = 0.09 m is at z = (0.09 - 0.06) / 0.165 zw.
      {{0.09, 0, (0.09 - 0.06) / 0.165 * zw - 0.004}, true},     // in the wall, below it
      {{0.09, 0, (0.09 - 0.06) / 0.165 * zw + 4 / ppm}, false},  // in the silo, above it
  };
  for (const Probe& pr : probes) {
    const Eigen::Vector2d px = ren.project(cam, pr.p);
    INFO("world (" << pr.p.x() << ", " << pr.p.z() << ") at pixel (" << px.x() << ", " << px.y()
                   << ")");
    CHECK(isBackground(img.at(int(px.x()), int(px.y())), style.background) != pr.wall);
  }
  // The orifice spans 0.12 m * ppm pixels: its edges project that far apart.
  const double span =
      (ren.project(cam, Vec3(0.06, 0, 0)) - ren.project(cam, Vec3(-0.06, 0, 0))).norm();
  CHECK_THAT(span, WithinRel(0.12 * ppm, 1e-9));
}

TEST_CASE("render: a mesh hopper solid hides a ball inside; cut open or glass shows it",
          "[render]") {
  // The conical hopper (scenes/cone_hopper_spheres.toml) with one 2 cm ball on its axis in
  // the cylinder, seen from the front level with it: the near wall covers the ball's pixel
  // when solid; "cut" leaves the near half out (the ball's own colour); "transparent" tints
  // the ball (neither the ball's colour nor the wall's grey).
  const Scene sc = loadScene(std::string(FACET_SOURCE_DIR) + "/scenes/cone_hopper_spheres.toml",
                             {"particles.r5mm.diameter=0.02"});
  BuiltScene b;
  buildScene(sc, b);
  Simulator sim(b.model);
  for (int i : b.particles) sim.deactivate(i);
  int ball = -1;
  for (int i : b.particles)
    if (b.set_of[i] == 4) ball = i;
  REQUIRE(ball >= 0);
  const Vec3 centre(0, 0, 0.18);
  sim.activate(ball, centre, Quat::Identity());
  Renderer ren(320, 320);
  Camera cam;
  cam.orthographic = false;
  cam.eye = Vec3(0, -0.5, 0.18);
  cam.target = centre;
  cam.fov_deg = 30;
  SceneView view = sceneView(sc, b);
  auto pixel = [&](FrameStyle::Walls walls) {
    FrameStyle style;
    style.overlay = false;
    style.wall_mode = walls;
    const Image img = ren.draw(view, sim.state(), cam, style);
    const Eigen::Vector2d px = ren.project(cam, centre);
    return img.at(int(px.x()), int(px.y()));
  };
  const Rgb solid = pixel(FrameStyle::Walls::Solid), cut = pixel(FrameStyle::Walls::Cut),
            glass = pixel(FrameStyle::Walls::Transparent);
  const Rgb pink = kindColor(sc.particles[4].name, 4);
  auto near = [](Rgb a, Rgb c, int tol) {
    return std::abs(a.r - c.r) <= tol && std::abs(a.g - c.g) <= tol && std::abs(a.b - c.b) <= tol;
  };
  INFO("solid " << int(solid.r) << "," << int(solid.g) << "," << int(solid.b) << "; cut "
                << int(cut.r) << "," << int(cut.g) << "," << int(cut.b) << "; glass "
                << int(glass.r) << "," << int(glass.g) << "," << int(glass.b));
  // Lit, the ball's centre pixel is its colour scaled by the light: the same hue.
  auto hueOf = [](Rgb c) {
    return std::atan2(std::sqrt(3.0) * (c.g - c.b), 2.0 * c.r - c.g - c.b);
  };
  CHECK(std::abs(solid.r - solid.g) < 12);  // grey
  CHECK(std::abs(hueOf(cut) - hueOf(pink)) < 0.1);
  CHECK(!near(glass, cut, 3));
  CHECK(!near(glass, solid, 3));
}

TEST_CASE("render: a frame of a known state matches the stored image", "[render]") {
  const Scene sc = loadScene(std::string(FACET_SOURCE_DIR) + "/scenes/slice_hopper_60_dice.toml");
  BuiltScene b;
  buildScene(sc, b);
  Simulator sim(b.model);
  int k = 0;
  for (int i : b.particles) {
    if (k < 40)
      sim.setPose(i, Vec3(-0.2 + 0.022 * (k % 19), 0, 0.12 + 0.022 * (k / 19)),
                  Quat(Eigen::AngleAxisd(0.7 * k, Vec3(1, 2, 3).normalized())));
    else
      sim.deactivate(i);
    ++k;
  }
  Renderer ren(320, 240);
  const Camera cam = cameraPreset("front", sc, b, 320.0 / 240);
  const Image img = ren.draw(sceneView(sc, b), sim.state(), cam, FrameStyle{});
  const std::string ref = std::string(FACET_SOURCE_DIR) + "/tests/data/render_reference.png";
  if (std::getenv("FACET_UPDATE_REFERENCE")) writePng(ref, img);
  const Image want = readPng(ref);
  REQUIRE(want.width == img.width);
  REQUIRE(want.height == img.height);
  // Mesa versions may round a few edge pixels differently: at most 0.5 % of the pixels may
  // differ, by a mean of under 1 level in 255.
  long differ = 0;
  double sum = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3) {
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(img.rgb[i + c] - want.rgb[i + c]));
    differ += d > 8;
    sum += d;
  }
  const double n = img.rgb.size() / 3.0;
  CHECK(differ / n < 0.005);
  CHECK(sum / n < 1.0);
}

TEST_CASE("render: a movie of N frames has N frames (ffprobe)", "[render]") {
  REQUIRE(ffmpegAvailable());
  const std::string file = scratch("count.mp4");
  std::filesystem::remove(file);
  {
    MovieWriter mw(file, 64, 48, 10);
    for (int f = 0; f < 17; ++f) {
      Image img(64, 48, {static_cast<uint8_t>(10 * f), 80, 160});
      mw.add(img);
    }
    mw.finish();
  }
  const std::string out = scratch("count.txt");
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,codec_name -of csv=p=0 '" +
      file + "' > '" + out + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  CHECK(line == "h264,17");
  // A movie whose writer is dropped without finish() leaves no file behind.
  const std::string cut = scratch("cut.mp4");
  std::filesystem::remove(cut);
  {
    MovieWriter mw(cut, 64, 48, 10);
    mw.add(Image(64, 48));
  }
  CHECK_FALSE(std::filesystem::exists(cut));
  CHECK_FALSE(std::filesystem::exists(cut + ".partial.mp4"));
}

TEST_CASE("render: without ffmpeg a movie is a clear error", "[render]") {
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", "/nonexistent", 1);
  std::string what = "no error";
  try {
    MovieWriter mw(scratch("none.mp4"), 64, 48, 10);
  } catch (const std::exception& e) {
    what = e.what();
  }
  setenv("PATH", path.c_str(), 1);
  CHECK_THAT(what, Contains("ffmpeg is not installed"));
}

TEST_CASE("render: the photo beside the frame has the frame's scale", "[render]") {
  // A synthetic photo at 2000 px/m: two dark marks 0.3 m apart at (x, z) = (-0.15, 0) and
  // (0.15, 0), at photo pixels (100, 500) and (700, 500).
  Image photo(800, 600, {255, 255, 255});
  photo.fillRect(97, 497, 104, 504, {0, 0, 0});
  photo.fillRect(697, 497, 704, 504, {0, 0, 0});
  const PhotoCalibration cal = parseCalibration("100,500,700,500", "-0.15,0,0.15,0");
  Renderer ren(400, 400);
  Camera cam;
  cam.eye = Vec3(0, -1, 0.05);
  cam.target = Vec3(0, 0, 0.05);
  cam.half_height = 0.2;  // 1000 px/m
  const Image frame(400, 400, {250, 250, 250});
  const Image pair = compareWithPhoto(frame, ren, cam, photo, cal);
  REQUIRE(pair.width == 400 + 8 + 400);
  // In the right half, the marks sit where the camera puts their world points.
  for (double x : {-0.15, 0.15}) {
    const Eigen::Vector2d p = ren.project(cam, Vec3(x, 0, 0));
    const Rgb c = pair.at(408 + int(p.x()), int(p.y()));
    INFO("mark at x = " << x << " m, pixel " << p.transpose());
    CHECK(c.r < 100);
    // 5 px away (2.5 photo px at half scale... outside the 7-photo-px mark): white.
    CHECK(pair.at(408 + int(p.x()) + 6, int(p.y())).r > 200);
  }
  CHECK_THROWS_WITH(parseCalibration("1,2,3", "0,0,1,1"), Contains("four numbers"));
}
