// The offscreen renderer (OSMesa, an OpenGL 4.5 core context on Mesa's software rasteriser):
// particles drawn from their own faces (a d10's kites as kites) with their rounding, walls,
// the transparent plates and the gate, coloured by particle kind or speed, with a time stamp,
// a scale bar and a legend. The physics does not depend on this library.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/state.h"
#include "image.h"
#include "scene/scene.h"

namespace facet {
struct Scene;
struct BuiltScene;
}  // namespace facet

namespace facet::render {

struct Camera {
  bool orthographic = true;
  Vec3 eye = Vec3(0, -2, 0), target = Vec3::Zero(), up = Vec3::UnitZ();
  double half_height = 0.35;                // orthographic: half the visible height (m)
  double fov_deg = 30;                      // perspective: vertical field of view (deg)
  double near_clip = 0.01, far_clip = 100;  // (m)
};

// Cameras for a scene: "front" (orthographic through the front plate, the whole hopper),
// "orifice" (orthographic, framing the orifice, 2.5 orifice lengths high), "perspective"
// (from `distance` m in front with `fov_deg`). Throws std::invalid_argument for other names.
Camera cameraPreset(const std::string& name, const Scene& scene, const BuiltScene& built,
                    double aspect, double distance = 1.5, double fov_deg = 30);
// The scene's [render] camera: the preset, with the scene's eye, target and half height.
Camera sceneCamera(const Scene& scene, const BuiltScene& built);

struct FrameStyle {
  ColorMode color = ColorMode::Set;
  double speed_max = 1.0;  // top of the colour bar (m/s for speed, rad/s for spin)
  bool overlay = true;     // time stamp, scale bar, legend
  bool walls = true;
  bool plates = true;  // the transparent front and back plates
  // Walls other than planes: solid, cut open (the pieces whose centre lies on the camera's
  // side of the upright plane through the target facing it are left out), or transparent.
  enum class Walls { Solid, Cut, Transparent } wall_mode = Walls::Solid;
  Rgb background = {250, 250, 250};
};

// What to draw besides the bodies: names and sets of the particles, the hopper (for plates).
struct SceneView {
  const Model* model = nullptr;
  std::vector<int> set_of;             // per body: particle set, -1 for walls
  std::vector<std::string> set_names;  // per set
  int gate = -1;                       // body index of the orifice gate, -1 if none
  bool plates = false;                 // the planes normal to y are the hopper's plates
  double plate_width = 0, plate_bottom = 0, plate_top = 0;  // their drawn extent (m)
};
SceneView sceneView(const Scene& scene, const BuiltScene& built);
FrameStyle sceneStyle(const Scene& scene);  // colours from the scene's [render]

// The colour of a particle set: dice-like colours by name (d4 red, d6 ivory, d8 blue, d10
// green, d20 orange, spheres pink), else a palette by index.
Rgb kindColor(const std::string& set_name, int set_index);

class Renderer {
 public:
  // Throws std::runtime_error if no OSMesa 4.5 core context can be made.
  Renderer(int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Image draw(const SceneView& view, const State& state, const Camera& camera,
             const FrameStyle& style);
  int width() const { return width_; }
  int height() const { return height_; }
  // Pixel position (x right, y down from the top-left corner) of world point p.
  Eigen::Vector2d project(const Camera& camera, const Vec3& p) const;
  // Orthographic cameras: pixels per metre.
  double pixelsPerMetre(const Camera& camera) const { return 0.5 * height_ / camera.half_height; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_, height_;
};

}  // namespace facet::render
