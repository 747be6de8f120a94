// Basic math types shared by the whole code base. SI units throughout (m, kg, s).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace facet {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
constexpr double kPi = 3.14159265358979323846;
}  // namespace facet
