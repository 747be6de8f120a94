// Frames of a running (or replayed) scene: rendered with the scene's [render] settings, piped
// into a movie and, on request or when ffmpeg is missing, written as PNG files.
#pragma once
#include <memory>
#include <ostream>
#include <string>

#include "movie.h"
#include "renderer.h"

namespace facet {
class Simulator;
struct Scene;
struct BuiltScene;
}  // namespace facet

namespace facet::render {

class FrameRecorder {
 public:
  // Frames go to out_dir/frames/frame_NNNNN.png and out_dir/movie.mp4.
  FrameRecorder(const Scene& scene, const BuiltScene& built, const std::string& out_dir,
                std::ostream* log);
  ~FrameRecorder();
  void frame(const State& state);
  // Closes the movie; returns what was written, for the log.
  std::string finish();
  int frames() const { return frames_; }
  const Camera& camera() const { return camera_; }
  Renderer& renderer() { return renderer_; }

 private:
  Renderer renderer_;
  SceneView view_;
  Camera camera_;
  FrameStyle style_;
  std::string dir_;
  std::unique_ptr<MovieWriter> movie_;
  bool png_ = false;
  int frames_ = 0;
  std::string note_;
};

}  // namespace facet::render
