// RGB images: PNG in and out (libpng), drawing of text, boxes and colour bars for overlays,
// scaling and side-by-side composition. Rows run top to bottom.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace facet::render {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, top row first

  Image() = default;
  Image(int w, int h, Rgb fill = {255, 255, 255});
  Rgb at(int x, int y) const {
    const uint8_t* p = &rgb[3 * (static_cast<size_t>(y) * width + x)];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    uint8_t* p = &rgb[3 * (static_cast<size_t>(y) * width + x)];
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }
  void fillRect(int x0, int y0, int x1, int y1, Rgb c);  // [x0, x1) x [y0, y1)
  // Text in a 5 x 7 pixel font scaled by `scale`, top-left at (x, y); returns the width.
  int text(int x, int y, const std::string& s, Rgb c, int scale = 2);
  static int textWidth(const std::string& s, int scale = 2) {
    return static_cast<int>(s.size()) * 6 * scale;
  }
};

// Writes through a temporary file and a rename. Throws std::runtime_error naming the file.
void writePng(const std::string& path, const Image& img, int compression = 1);
Image readPng(const std::string& path);

Image resized(const Image& img, int w, int h);  // bilinear
// a and b side by side (b's height matched to a's by padding), with a gap of `gap` pixels.
Image sideBySide(const Image& a, const Image& b, int gap = 8);

}  // namespace facet::render
