#include "compare.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace facet::render {
namespace {

std::vector<double> numbers(const std::string& text, const char* what) {
  std::vector<double> v;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument(std::string(what) + " '" + text +
                                  "': expected four numbers a,b,c,d");
    }
  }
  if (v.size() != 4)
    throw std::invalid_argument(std::string(what) + " '" + text +
                                "': expected four numbers a,b,c,d");
  return v;
}

}  // namespace

PhotoCalibration parseCalibration(const std::string& pixels, const std::string& world) {
  const auto p = numbers(pixels, "--photo-points"), w = numbers(world, "--world-points");
  PhotoCalibration c{{p[0], p[1]}, {p[2], p[3]}, {w[0], w[1]}, {w[2], w[3]}};
  if ((c.pixel2 - c.pixel1).norm() < 1 || (c.world2 - c.world1).norm() <= 0)
    throw std::invalid_argument("the two calibration points must be distinct");
  return c;
}

Image compareWithPhoto(const Image& frame, const Renderer& renderer, const Camera& camera,
                       const Image& photo, const PhotoCalibration& cal) {
  if (!camera.orthographic)
    throw std::invalid_argument("--compare needs an orthographic camera (front or orifice)");
  // Photo pixels per metre, and where the world origin (x = 0, z = 0) sits in the photo.
  const double photoPpm = (cal.pixel2 - cal.pixel1).norm() / (cal.world2 - cal.world1).norm();
  const Eigen::Vector2d origin =
      cal.pixel1 - photoPpm * Eigen::Vector2d(cal.world1.x(), -cal.world1.y());
  const double ppm = renderer.pixelsPerMetre(camera);
  // Each frame pixel: its world (x, z), then the photo pixel there (bilinear).
  Image out(frame.width, frame.height, {128, 128, 128});
  const Eigen::Vector2d c0 = renderer.project(camera, camera.target);
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) {
      const double wx = camera.target.x() + (x + 0.5 - c0.x()) / ppm;
      const double wz = camera.target.z() - (y + 0.5 - c0.y()) / ppm;
      const double px = origin.x() + wx * photoPpm - 0.5, py = origin.y() - wz * photoPpm - 0.5;
      const int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
      if (x0 < 0 || y0 < 0 || x0 + 1 >= photo.width || y0 + 1 >= photo.height) continue;
      const double fx = px - x0, fy = py - y0;
      const Rgb a = photo.at(x0, y0), b = photo.at(x0 + 1, y0), c = photo.at(x0, y0 + 1),
                d = photo.at(x0 + 1, y0 + 1);
      auto mix = [&](uint8_t A, uint8_t B, uint8_t C, uint8_t D) {
        return static_cast<uint8_t>(
            std::lround((1 - fy) * ((1 - fx) * A + fx * B) + fy * ((1 - fx) * C + fx * D)));
      };
      out.set(x, y, {mix(a.r, b.r, c.r, d.r), mix(a.g, b.g, c.g, d.g), mix(a.b, b.b, c.b, d.b)});
    }
  return sideBySide(frame, out);
}

}  // namespace facet::render
