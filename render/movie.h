// Movies: frames piped to ffmpeg as raw RGB and encoded as H.264 MP4. The file is written
// under a temporary name and renamed by finish(), so a movie is complete or absent.
#pragma once
#include <cstdio>
#include <string>

#include "image.h"

namespace facet::render {

// True if an ffmpeg program is on the PATH.
bool ffmpegAvailable();

class MovieWriter {
 public:
  // Throws std::runtime_error when ffmpeg is missing (say so: frames can still be written as
  // PNG) or the size is odd (H.264 with 4:2:0 chroma needs even sizes).
  MovieWriter(const std::string& path, int width, int height, double fps);
  ~MovieWriter();  // without finish(): the partial movie is removed
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;
  void add(const Image& frame);
  void finish();
  int frames() const { return frames_; }

 private:
  std::string path_, tmp_;
  int width_, height_, frames_ = 0;
  std::FILE* pipe_ = nullptr;
};

}  // namespace facet::render
