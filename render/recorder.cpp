#include "recorder.h"

#include <cstdio>
#include <filesystem>

#include "scene/scene.h"

namespace facet::render {

FrameRecorder::FrameRecorder(const Scene& sc, const BuiltScene& b, const std::string& out_dir,
                             std::ostream* log)
    : renderer_(sc.render.width, sc.render.height), view_(sceneView(sc, b)), dir_(out_dir) {
  camera_ = sceneCamera(sc, b);
  style_ = sceneStyle(sc);
  png_ = sc.render.frames;
  try {
    movie_ = std::make_unique<MovieWriter>(dir_ + "/movie.mp4", sc.render.width, sc.render.height,
                                           sc.render.movie_fps);
  } catch (const std::exception& e) {
    note_ = std::string("error: ") + e.what();
    if (log) *log << note_ << std::endl;
    png_ = true;
  }
  if (png_) std::filesystem::create_directories(dir_ + "/frames");
}

FrameRecorder::~FrameRecorder() = default;

void FrameRecorder::frame(const State& state) {
  const Image img = renderer_.draw(view_, state, camera_, style_);
  if (movie_) movie_->add(img);
  if (png_) {
    char name[64];
    std::snprintf(name, sizeof name, "/frames/frame_%05d.png", frames_);
    writePng(dir_ + name, img);
  }
  ++frames_;
}

std::string FrameRecorder::finish() {
  std::string what = std::to_string(frames_) + " frames";
  const bool movie = movie_ != nullptr;
  if (movie) {
    movie_->finish();
    what += " in " + dir_ + "/movie.mp4";
    movie_.reset();
  }
  if (png_) what += (movie ? " and as PNG in " : " as PNG in ") + dir_ + "/frames/";
  if (!note_.empty()) what += " (" + note_ + ")";
  return what;
}

}  // namespace facet::render
