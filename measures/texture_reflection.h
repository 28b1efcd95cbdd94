#pragma once
// Texture reflection asymmetry (the MSc report's "Measure Two").
//
// Per frame: the face is mapped into a canonical frontal frame by a piecewise-affine warp from
// the frame's landmarks to the scheme's mirror-symmetric reference shape (so the symmetry axis
// is the canvas's vertical centre line and no cropping is guessed), converted to grey, and each
// pixel of the subject's left half is compared with its mirror partner on the right half after
// the two halves' mean intensities are equalised (each half's mean is subtracted: the report's
// guard against light from one side).
//
// Columns (grey levels, 0-255):
//   texture_asym_mean      mean |(L - mean L) - (R - mean R)| over the mirror pixel pairs
//   texture_asym_median    median of the same
//   texture_asym_<r>       mean over the pixels of region r (each pixel belongs to the
//                          region of its nearest reference landmark)
// Frames with success = 0 or without an image give no value.
//
// With pose_masked (the pose step on), a mirror pair is compared only when both its pixels
// lie on a part of the face that faces the camera within max_surface_angle_deg: each
// triangle of the landmarks' triangulation is taken in 3-D from the fitted model's points
// (HeadPose::points_mm), and its normal's angle to the camera ray through it decides. So the
// half turning away drops out where it is seen too obliquely to compare (stretched into the
// canvas from a few pixels, shaded by the turn), and its partner with it. An extra column,
//   texture_pairs_used     the share of the mirror pixel pairs compared (0-1),
// says how much was left. A frame without a pose, or one the pose stage excluded (turned
// beyond the yaw limit), gets no values, with the pose's reason.

#include <memory>

#include "framework/core/measure.h"
#include "framework/geometry/landmark_scheme.h"

namespace hemiface {

struct TextureReflectionOptions {
  // Canonical frame resolution: pixels per inter-ocular distance (canvas 2x this square).
  int pixels_per_iod = 64;
  // Subtract each half's mean intensity before comparing.
  bool equalise_halves = true;
  // Mask by the fitted head pose (see above), and the largest angle (degrees) between a
  // triangle's normal and the camera ray for its pixels to be compared.
  bool pose_masked = false;
  double max_surface_angle_deg = 60;

  bool Check(std::string* error) const;
};

// Throws Error(kUsage) if options fail Check or the scheme has no reference shape or its
// reference shape is not mirror-symmetric.
std::unique_ptr<Measure> CreateTextureReflection(const TextureReflectionOptions& options, const LandmarkScheme& scheme);

}  // namespace hemiface
