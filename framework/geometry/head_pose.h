#pragma once
// HeadPose: the 3-D pose of the head in one frame, fitted to the tracker's landmarks after
// tracking and before the measures (framework/pose/head_pose_fitter.h). Carried with the frame's
// TrackResult; a measure that wants the face as seen from the front reads `frontal` and never
// refits.
//
// Conventions (as OpenFace's): camera frame x right, y down, z forward (mm); head frame as in
// face_model_3d.h (x toward the subject's left, y down, z into the head). Angles in radians,
// R = Rx(pose_Rx) * Ry(pose_Ry) * Rz(pose_Rz), taken RELATIVE TO THE CAMERA RAY through the
// face (0, 0, 0 = the face looks straight at the camera, wherever it is in the image).
// pose_Ry (yaw) is positive when the subject turns to their own right, pose_Rx (pitch)
// positive when they look down, pose_Rz (roll) positive when the head tilts toward their own
// left shoulder (clockwise in the image).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "framework/geometry/landmarks.h"

namespace hemiface {

// A pinhole camera (pixels).
struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;

  // OpenFace's default for a camera of unknown focal length: fx = fy = 500 * width / 640,
  // principal point at the image centre; `focal_length_px` > 0 overrides fx = fy.
  static Camera ForImage(int width, int height, double focal_length_px = 0);

  // The pixel a camera-frame point (mm, z > 0) projects to.
  Eigen::Vector2d Project(const Eigen::Vector3d& point) const {
    return Eigen::Vector2d(fx * point.x() / point.z() + cx, fy * point.y() / point.z() + cy);
  }
  // The camera-frame point at depth `z` (mm) that projects to `pixel`: its ray met at that depth.
  Eigen::Vector3d PointOnRay(const Eigen::Vector2d& pixel, double z) const {
    return Eigen::Vector3d((pixel.x() - cx) / fx * z, (pixel.y() - cy) / fy * z, z);
  }
};

struct HeadPose {
  bool success = false;   // the fit converged; the values below are set
  std::string message;    // why not ("pose fit did not converge: ..."), or why `excluded`
  // Set when the fit succeeded but the frame is beyond a limit of the pose stage (e.g. "head
  // turned 38 deg, limit 35 deg"): the pose is written, measures give no values.
  bool excluded = false;

  Eigen::Matrix3d camera_from_head = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();  // camera frame: the model's landmark centroid
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();           // pose_Rx, pose_Ry, pose_Rz (see above)
  double residual_px = 0;       // RMS distance between the landmarks and the fitted model's projection
  double residual = 0;          // the same over the landmarks' inter-ocular distance
  int iterations = 0;
  Eigen::VectorXd expression;   // the fitted expression weights, in HeadPoseFitter::expression_names()'s order
  Points3 points_mm;            // the fitted model's points, camera frame (jaw: on the outline)
  // The observed landmarks as seen from the front: the fitted model in the head frame, viewed
  // along its z axis (orthographic), plus each landmark's 2-D residual lifted to the model
  // point's depth and rotated into the head frame (jaw points: their residual from the
  // outline, added to the outline seen from the front). x, y in pixels at the face's distance
  // (head-frame mm * fx / pose_Tz); x toward the subject's left, y down, so for a frontal face
  // it matches the image up to translation.
  Points frontal;
  double px_per_mm = 0;  // the scale of `frontal`: fx / pose_Tz
  // What the pose stage's turn calibration removed from `frontal`: per point (N x 2), this
  // much of the frontal inter-ocular distance per radian of pose_Ry (0 for points it does
  // not calibrate); empty when none. A measure that compares the frame with another face seen at another yaw (the
  // movement measure's neutral) removes the same from that face.
  Points turn_per_radian;
};

// A pose another tool estimated for the frame, read with its landmarks (the replay tracker
// reads OpenFace's pose_Tx..pose_Rz columns, which hemiface's frames.csv also writes): the
// pose stage compares its own fit with it and reports how well they agree; it never uses it
// in place of the fit, whose identity and expression the frontal measures need.
struct ReportedPose {
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();  // pose_Tx, pose_Ty, pose_Tz
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();           // pose_Rx, pose_Ry, pose_Rz (radians)
};

// Euler angles (Rx, Ry, Rz) of R = Rx * Ry * Rz, and back.
Eigen::Vector3d EulerXYZ(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d RotationXYZ(const Eigen::Vector3d& euler);

// The rotation that takes the camera's optical axis (0, 0, 1) onto the ray toward `point`.
Eigen::Matrix3d RayFromCamera(const Eigen::Vector3d& point);

}  // namespace hemiface
