#include "framework/geometry/head_pose.h"

#include <algorithm>
#include <cmath>

namespace hemiface {

Camera Camera::ForImage(int width, int height, double focal_length_px) {
  Camera c;
  c.fx = c.fy = focal_length_px > 0 ? focal_length_px : 500.0 * width / 640.0;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

Eigen::Vector3d EulerXYZ(const Eigen::Matrix3d& r) {
  // R = Rx(a) Ry(b) Rz(c): r02 = sin b, r12 = -sin a cos b, r22 = cos a cos b,
  // r01 = -cos b sin c, r00 = cos b cos c.
  const double b = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  const double a = std::atan2(-r(1, 2), r(2, 2));
  const double c = std::atan2(-r(0, 1), r(0, 0));
  return {a, b, c};
}

Eigen::Matrix3d RotationXYZ(const Eigen::Vector3d& e) {
  return (Eigen::AngleAxisd(e.x(), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(e.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(e.z(), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Matrix3d RayFromCamera(const Eigen::Vector3d& point) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), point.normalized()).toRotationMatrix();
}

}  // namespace hemiface
