#include "movie.h"

#include <cstdlib>
#include <stdexcept>

namespace facet::render {

bool ffmpegAvailable() {
  return std::system("command -v ffmpeg > /dev/null 2>&1") == 0;
}

MovieWriter::MovieWriter(const std::string& path, int width, int height, double fps)
    : path_(path), tmp_(path + ".partial.mp4"), width_(width), height_(height) {
  if (!ffmpegAvailable())
    throw std::runtime_error("cannot write the movie " + path +
                             ": ffmpeg is not installed (apt install ffmpeg); the PNG frames "
                             "are written all the same");
  if (width % 2 || height % 2)
    throw std::runtime_error("movie " + path + ": H.264 needs an even width and height, got " +
                             std::to_string(width) + "x" + std::to_string(height));
  if (!(fps > 0)) throw std::runtime_error("movie " + path + ": the frame rate must be > 0");
  const std::string cmd = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " +
                          std::to_string(width) + "x" + std::to_string(height) + " -r " +
                          std::to_string(fps) + " -i - -c:v libx264 -pix_fmt yuv420p '" + tmp_ +
                          "'";
  pipe_ = popen(cmd.c_str(), "w");
  if (!pipe_) throw std::runtime_error("cannot start ffmpeg for " + path);
}

MovieWriter::~MovieWriter() {
  if (pipe_) {
    pclose(pipe_);
    std::remove(tmp_.c_str());
  }
}

void MovieWriter::add(const Image& f) {
  if (!pipe_) throw std::runtime_error("movie " + path_ + " is already finished");
  if (f.width != width_ || f.height != height_)
    throw std::runtime_error("movie " + path_ + ": frame size changed");
  if (std::fwrite(f.rgb.data(), 1, f.rgb.size(), pipe_) != f.rgb.size())
    throw std::runtime_error("movie " + path_ + ": ffmpeg stopped taking frames");
  ++frames_;
}

void MovieWriter::finish() {
  if (!pipe_) return;
  const int rc = pclose(pipe_);
  pipe_ = nullptr;
  if (rc != 0) {
    std::remove(tmp_.c_str());
    throw std::runtime_error("movie " + path_ + ": ffmpeg failed (exit status " +
                             std::to_string(rc) + ")");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error("movie " + path_ + ": cannot rename " + tmp_);
}

}  // namespace facet::render
