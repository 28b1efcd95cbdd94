#pragma once
// How a tracker misplaces landmarks as the head turns, and its removal from the frontal view.
//
// The pose step frontalises each landmark where the tracker put it (head_pose.h). A tracker's
// placement, though, follows the turn in its own way: the pretrained dlib model slides its jaw
// outline and leans its other points with the yaw differently from where the 3-D model puts
// the outline, so that a symmetric face read from the front still grows "asymmetric" as it
// turns (docs/pose.md). A TrackerPoseBias holds, per landmark, that systematic displacement in
// the frontal view as a linear function of the fitted yaw, measured on 3-D phantoms of many
// faces (symmetric, turning, no expression: whatever the frontal view shows changing with the
// yaw there is the tracker's), and subtracts it.
//
// Text file (framework/pose/data/*_pose_bias.txt, embedded; derived by scripts/derive_pose_bias.sh):
//   hemiface-tracker-bias 1
//   name NAME                      e.g. dlib68
//   tracker TRACKER                the tracker it was measured for (e.g. dlib)
//   model_sha256 HEX               ... with this model file
//   scheme SCHEME                  the landmark scheme (ibug68)
//   normalisation A B              the points whose distance is the inter-ocular distance
//   faces N                        how many phantom faces it was measured on
//   points N                       then N lines:
//   INDEX AX AY                    frontal displacement per radian of pose_Ry, over the
//                                  inter-ocular distance (x toward the subject's left, y down)
// '#' lines are comments.

#include <istream>
#include <nlohmann/json.hpp>
#include <string>

#include "framework/geometry/landmarks.h"

namespace hemiface {

struct TrackerPoseBias {
  std::string name, tracker, model_sha256, scheme;
  int faces = 0;
  int normalisation_a = -1, normalisation_b = -1;
  Points per_radian;  // N x 2, over the inter-ocular distance

  // Subtracts the bias at `yaw` (pose_Ry, radians) from `frontal` (N x 2, pixels), scaled by
  // the frontal inter-ocular distance |frontal(a) - frontal(b)|. Requires frontal->rows() ==
  // per_radian.rows().
  void Remove(double yaw, Points* frontal) const;
};

// Throws Error(kModel) naming the line for a malformed file.
TrackerPoseBias ReadTrackerPoseBias(std::istream& in, const std::string& name);

// The pretrained dlib 68-point model's (framework/pose/data/dlib68_pose_bias.txt).
const TrackerPoseBias& BuiltinDlib68PoseBias();

// The built-in table measured for the landmarks of `tracker` (a registry name) described by
// `settings` (its Describe(): model_sha256 says which model), or null when there is none.
const TrackerPoseBias* BuiltinTrackerPoseBias(const std::string& tracker, const nlohmann::json& settings);

}  // namespace hemiface
