// Scene files (TOML): what to simulate and how. loadScene reads and checks a file (every
// key known, every value in range, errors naming the file, the line, the key, the value and
// what was expected); buildScene turns it into a Model. Units: SI throughout, angles in
// degrees where a key says so.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "core/model.h"
#include "geometry/hopper.h"
#include "shapes/library.h"

namespace facet {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The stages a scene runs, in order (run/ holds what each does).
enum class StageKind { Fill, Settle, Open, Discharge, Run };
const char* stageName(StageKind s);  // "fill", "settle", "open", "discharge", "run"
// The stage of that name; false if there is none.
bool stageFromName(const std::string& name, StageKind& out);

// How the renderer colours particles: by particle set, by speed (m/s), by spin (rad/s).
enum class ColorMode { Set, Speed, Spin };  // [render] color "kind", "speed", "spin"

// A calibration measurement ([measure]; run/measure.h makes it), the tests the dice study
// made to obtain its inputs: rebound, slide, rollout, repose.
struct MeasureSpec {
  std::string type;           // "" = none, else one of the above
  double expected = -1;       // the input it should recover (same units as the measurement)
  double ramp_foot_x = 0;     // rollout: x of the ramp's foot on the floor (m)
  double ramp_angle_deg = 0;  // rollout: the ramp's slope, for the corrected estimate (deg)
  double slide_onset = 1e-5;  // slide: displacement along the plane that marks slip (m)
};

// The most particles a scene may hold (about 0.4 kB of model and state each: 1e7 took
// 4.2 GB).
constexpr long kMaxParticles = 1000000;

struct ParticleSet {
  std::string name;
  enum Form { Sphere, Disc, Mesh } form = Sphere;
  ShapeSource source;    // Mesh: file (resolved against the scene's folder), scale, size
  double diameter = 0;   // Sphere, Disc (m)
  double thickness = 0;  // Disc (m)
  int count = 0;
  std::string material;
  std::vector<Vec3> positions;         // optional fixed start positions (m), one per particle
  Vec3 velocity = Vec3::Zero();        // start velocity of fixed-position particles (m/s)
  Vec3 spin = Vec3::Zero();            // their angular velocity (rad/s)
  double tilt_deg = 0;                 // their rotation about y (deg)
  Vec3 rotation_axis = Vec3::UnitY();  // or a rotation about any axis: [ax, ay, az, deg]
  double rotation_deg = 0;
};

// The scene's [hopper]: the slice hopper's geometry (geometry/hopper.h) and its material.
struct HopperSpec : SliceHopper {
  bool enabled = false;
  std::string material;
};

struct WallSpec {
  enum Type { Plane, Box, Mesh } type = Plane;
  std::string name;
  Vec3 point = Vec3::Zero();         // Plane: a point on it; Box, Mesh: centre / position (m)
  Vec3 normal = Vec3::UnitZ();       // Plane: unit normal pointing at the particles
  Vec3 half_extents = Vec3::Zero();  // Box (m)
  Vec3 axis = Vec3::UnitY();         // Box, Mesh: rotation axis
  double angle_deg = 0;              // Box, Mesh: rotation about axis (deg)
  std::string file;                  // Mesh
  double unit_scale = 1;             // Mesh
  std::string material;
  Motion motion;
  // The orifice's gate in a scene without a [hopper] (a plane or box whose top is the orifice
  // plane z = 0): removed, or slid out (a box), by the "open" stage.
  bool gate = false;
};

struct Scene {
  std::string path, dir, name;  // the file, its folder, the scene's name
  uint64_t seed = 1;
  bool two_d = false;
  bool dt_auto = true;
  double dt = 0;                  // (s) when not auto
  std::string dt_where;           // file:line of the dt key, for errors
  double steps_per_contact = 50;  // auto: dt = contact time / this, within the stability limit
  Options options;
  std::vector<Material> materials;
  std::vector<PairOverride> pairs;
  std::vector<ParticleSet> particles;
  HopperSpec hopper;
  std::vector<WallSpec> walls;
  std::vector<StageKind> stages;  // in order
  bool runs(StageKind s) const;   // whether `stages` holds s
  struct Fill {
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // region (m); default: the silo's top
    bool region_given = false;
    // region = "silo": anywhere inside the hopper (above the gate, within its walls), for
    // particles too soft to be dropped from the top (placed where they fit, they fall only
    // as the packing under them closes up).
    bool whole_silo = false;
    double rate = 500;         // particles per second
    double max_time = 5;       // (s)
    double speed = 0;          // initial downward speed (m/s)
    bool random_order = true;  // false: the sets one after another, in file order (layers)
    // > 0: this stage steps at contact time / this (within the stability limit) instead of
    // the scene's dt; 0: the scene's dt. The pour prepares a packing; it need not be resolved
    // as finely as the discharge that is measured.
    double steps_per_contact = 0;
  } fill;
  struct Settle {
    double ke_per_particle = 1e-6;         // (J)
    double max_time = 3, min_time = 0.05;  // (s)
    double steps_per_contact = 0;          // as for fill: 0 = the scene's dt
  } settle;
  struct Open {
    double delay = 0;  // (s) after the previous stage
    // How the gate goes: removed in one step, or pulled out sideways as a real slice
    // hopper's plate is, at `speed` along +x (the orifice's length) or +y (across the gap),
    // its friction acting on the particles while it moves; it is removed once clear.
    bool slide = false;
    double speed = 0.5;  // (m/s): a hand or a pneumatic cylinder pulls at 0.2 to 1 m/s
    Vec3 direction = Vec3::UnitX();
  } open;
  struct Discharge {
    double max_time = 10;      // (s)
    double blocked_after = 1;  // no particle out for this long = blocked (s)
    double exit_depth = 0.05;  // particles this far below the orifice are out (m)
    // The opening's width (m), for telling an arch over it from dead zones beside it: the
    // [hopper]'s slot along x, or without one a round hole of this diameter about the z axis.
    double orifice = 0;
  } discharge;
  struct Run {
    double duration = 1;  // (s), the plain "run" stage
  } run;
  struct Output {
    double snapshot_interval = 0;  // (s); 0 = stage ends only
    // Wall-clock seconds between checkpoints (run/checkpoint.h; also one when interrupted);
    // 0 = only when interrupted.
    double checkpoint_interval = 600;
    bool vtk = true;
    double curve_interval = 0.01;  // (s)
  } output;
  struct Render {
    double fps = 0;         // frames per simulated second while running; 0 = no frames
    double movie_fps = 25;  // playback rate of the movie (frames/s): fps / movie_fps = slow-down
    std::string camera = "front";  // front | orifice | perspective
    ColorMode color = ColorMode::Set;
    double speed_max = 1;            // top of the colour bar (m/s for speed, rad/s for spin)
    int width = 1280, height = 720;  // (px)
    bool frames = false;             // also keep each frame as PNG (always when ffmpeg is missing)
    double distance = 1.5;           // perspective camera distance (m)
    double fov = 30;                 // perspective field of view (deg)
    bool custom_view = false;        // eye and target given: they replace the preset's
    Vec3 eye = Vec3::Zero(), target = Vec3::Zero();  // (m)
    double half_height = 0;  // orthographic half height (m), 0 = the preset's
    // How walls other than planes are drawn: "solid"; "cut", the pieces between the camera
    // and its target left out (a hopper cut open along the view); "transparent", tinted glass.
    std::string walls = "solid";
  } render;
  MeasureSpec measure;                 // a calibration measurement ([measure]), if any
  std::vector<std::string> overrides;  // the --set assignments applied, for the log
};

// Reads `path` and applies `overrides` ("key.path=value", the value in TOML syntax, a bare
// word taken as a string). Throws SceneError.
Scene loadScene(const std::string& path, const std::vector<std::string>& overrides = {});

// The model of a scene with the bookkeeping the stages need.
struct BuiltScene {
  Model model;
  std::vector<int> particles;         // body indices of the particles, in pouring order
  std::vector<int> set_of;            // per body: particle set index, -1 for walls
  std::vector<int> set_shape;         // per particle set: its model shape (sets may be empty)
  int gate = -1;                      // body index of the orifice gate, -1 if none
  int vibrator = -1;                  // body index of the hopper's vibrator, -1 if none
  double exit_z = -1e300;             // below this a particle is discharged (m)
  double total_mass = 0;              // (kg)
  std::vector<std::string> notes;     // mesh warnings and derived facts, for the summary
  std::vector<std::string> warnings;  // what checkFit found suspicious (run/describe.h)
  // The fastest impact the scene expects (m/s), at which Hertz's contact time and stiffness
  // set the time step, and where it comes from (for facet check).
  double impact_speed = 1;
  std::string impact_from;
};

// Builds the model; chooses dt when auto. Throws SceneError (with the file) or ModelError.
void buildScene(const Scene& scene, BuiltScene& out);

}  // namespace facet
