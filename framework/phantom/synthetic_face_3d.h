#pragma once
// Synthetic ground truth for the pose step: a FaceModel3d face (identity and expression
// weights) placed at a known pose and projected with a pinhole camera, its jaw points on the
// projected outline as a 2-D tracker puts them. Validation code (tests, benches, phantoms);
// it shares no code with the fitter: the outline is found by sampling each jaw point's
// cross-section circle densely and keeping the sample that lies outermost in the image.

#include <Eigen/Core>
#include <random>

#include "framework/geometry/head_pose.h"
#include "framework/geometry/landmarks.h"
#include "framework/pose/face_model_3d.h"

namespace hemiface {

struct SyntheticFace3d {
  Eigen::VectorXd identity;    // weights of the model's first identity modes
  Eigen::VectorXd expression;  // weights of the model's expressions (missing = 0)
  Eigen::VectorXd offset_mm;   // 3N, added to the shape (e.g. SymmetrisingOffset); may be empty
  // Pose: the face's landmark centroid at `position_mm` (camera frame), turned by `euler`
  // (pose_Rx, pose_Ry, pose_Rz, relative to the camera ray, as HeadPose reports them).
  Eigen::Vector3d position_mm = Eigen::Vector3d(0, 0, 700);
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();
};

// The face's 2-D landmarks; `noise_px` > 0 adds Gaussian noise of that sd to each coordinate.
Landmarks ProjectSyntheticFace3d(const FaceModel3d& model, const SyntheticFace3d& face, const Camera& camera,
                                 double noise_px = 0, std::mt19937* rng = nullptr);

// The face's points seen from the front (head frame x, y, mm; jaw points on the frontal outline).
Points FrontalSyntheticFace3d(const FaceModel3d& model, const SyntheticFace3d& face);

// The mirror image of an identity's shape averaged with itself is not in the model's span, so
// a symmetric face is made from the shape: each point averaged with its partner's mirror
// image (x -> -x). Returns the flat 3N displacement to add to a face to make it symmetric.
Eigen::VectorXd SymmetrisingOffset(const FaceModel3d& model, const Eigen::VectorXd& identity,
                                   const std::vector<int>& mirror_partner);

}  // namespace hemiface
