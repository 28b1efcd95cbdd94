#pragma once
// Landmarks: N points of one face in one image, in 0-based pixel coordinates
// (x right, y down), with a visibility flag per point; and 3-D points (Points3).

#include <Eigen/Core>
#include <vector>

namespace hemiface {

// N x 2, one row per point (x, y). Not interleaved.
using Points = Eigen::Matrix<double, Eigen::Dynamic, 2>;

// 3-D points, one row per point (x, y, z): the head model's and the mesh's (framework/pose/face_model_3d.h).
using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

struct Landmarks {
  Points points;
  // visible[i] is false when point i was not observed (occluded, outside the image, or
  // not given by the source). Measures skip pairs with an invisible point.
  std::vector<bool> visible;

  int size() const { return static_cast<int>(points.rows()); }

  static Landmarks AllVisible(Points points) {
    Landmarks lm;
    lm.visible.assign(static_cast<size_t>(points.rows()), true);
    lm.points = std::move(points);
    return lm;
  }
};

}  // namespace hemiface
