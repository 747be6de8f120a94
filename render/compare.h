// A simulated frame beside an experiment photo at the same scale and with the same crop. The
// photo is calibrated by two marked points whose world coordinates (x, z in metres, the
// front view's plane) are known, e.g. the orifice's two edges; the photo must be upright
// (x to the right, z up).
#pragma once
#include "image.h"
#include "renderer.h"

namespace facet::render {

struct PhotoCalibration {
  Eigen::Vector2d pixel1, pixel2;  // the marks in the photo (px, from the top-left corner)
  Eigen::Vector2d world1, world2;  // the same points as (x, z) (m)
};

// Parses "x1,y1,x2,y2". Throws std::invalid_argument naming `what`.
PhotoCalibration parseCalibration(const std::string& pixels, const std::string& world);

// The photo scaled to the frame's pixels per metre and cropped to the frame's view (grey
// where the photo has nothing), placed right of the frame. Orthographic cameras only.
Image compareWithPhoto(const Image& frame, const Renderer& renderer, const Camera& camera,
                       const Image& photo, const PhotoCalibration& cal);

}  // namespace facet::render
