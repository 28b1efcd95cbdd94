#pragma once
// Checks every tracker applies to decide that it has lost the face, shared so the dlib,
// AAM and ASM trackers lose and regain faces by the same rules.

#include <opencv2/core.hpp>
#include <string>

#include "framework/landmarks.h"

namespace hemiface {

// Why `points` cannot be the face tracked at `previous` in an image of `size`, or "" if
// they can: centroid outside the image, RMS size < 8 px, size change > 30% or centroid
// jump > one RMS size since the previous frame.
std::string ImplausibleTrack(const Points& points, const Points& previous, cv::Size size);

// The face cut out upright (points a and b, the scheme's normalisation points, level) at
// 32 x 32, grey, zero mean and unit norm: the dot product of two patches is their
// normalised cross-correlation. A featureless patch is all zero (similarity 0).
cv::Mat FacePatch(const cv::Mat& image, const Points& points, int a, int b);

// Below this patch similarity to the last confirmed look of the face, trackers confirm the
// face with the detector at once (a cut, an occlusion, the face leaving).
constexpr double kMinPatchSimilarity = 0.6;

}  // namespace hemiface
