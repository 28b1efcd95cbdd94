#pragma once
// Movement from neutral: how far each half of the face has moved from a neutral face.
//
// Per frame: the subject's left half (the left points of every mirror pair, plus the midline
// points) is aligned to the same points of the neutral face by translation and rotation
// (optionally scale); the RMS residual is the left movement L. The same for the right half
// gives R. Their mean is the overall movement (the report's "strength of expression"), and
// (L - R) / (L + R) the laterality index (+1: only the left half moves; -1: only the right).
//
// Columns: movement_left_px, movement_right_px, movement_px, then the same divided by the
// neutral face's inter-ocular distance (movement_left, movement_right, movement), and
// movement_laterality. With pose_corrected, in the head's frame (pixels at the neutral
// frame's distance).

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "framework/core/measure.h"
#include "framework/geometry/landmark_scheme.h"

namespace hemiface {

struct MovementOptions {
  // The neutral face (scheme points, image pixels). Required.
  Points neutral;
  // How the neutral face was chosen (frame, rule), for summary.json.
  nlohmann::json neutral_origin;
  // Also allow scale when aligning a half to the neutral half.
  bool allow_scale = false;
  // Count the midline points in both halves.
  bool include_midline = true;
  // Measure in the head's frame (HeadPose::frontal, from the pipeline's pose step), so that
  // turning the head is not movement: `neutral` is then the neutral frame's frontal points
  // and `neutral_px_per_mm` their scale; each frame's frontal points are brought to that
  // scale. A frame without a pose, or one the pose stage excluded, gets no values.
  bool pose_corrected = false;
  double neutral_px_per_mm = 0;
  // The neutral frame's yaw (pose_Ry, radians): a frame's HeadPose::turn_per_radian is
  // removed from the neutral at this yaw too, so that the neutral frame's own movement is 0.
  double neutral_yaw = 0;

  bool Check(const LandmarkScheme& scheme, std::string* error) const;
};

// Throws Error(kUsage) when options.Check fails.
std::unique_ptr<Measure> CreateMovement(const MovementOptions& options, const LandmarkScheme& scheme);

// One tracked frame of the first seconds, for choosing the neutral face.
struct NeutralCandidate {
  int64_t frame = -1;
  bool success = false;
  Points points;
};

// The automatic neutral rule: the most typical low-motion frame. Shapes are similarity-aligned
// to the first one; among frames whose change from the previous valid frame is at most the
// median change, the one closest to the coordinate-wise median shape wins. Returns the index
// into `candidates`, or -1 if no candidate has success.
int ChooseNeutralFrame(const std::vector<NeutralCandidate>& candidates);

}  // namespace hemiface
