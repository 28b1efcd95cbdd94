#pragma once
// Checks every tracker applies to decide that it has lost the face, shared so the dlib,
// AAM and ASM trackers lose and regain faces by the same rules.

#include <opencv2/core.hpp>
#include <string>

#include "backends/common/face_detector.h"
#include "framework/geometry/landmarks.h"
#include "framework/util/binary_io.h"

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

// The detector's confirmation that a tracked face is still the face: every `interval` frames,
// and at once when the face patch's similarity to its look at the last confirmation falls
// below kMinPatchSimilarity, the detector must find a face overlapping the tracked box (IoU >=
// 0.3). Shared by every tracker, with the same counts in their descriptions.
class FaceConfirmation {
 public:
  FaceConfirmation(int interval, int normalisation_a, int normalisation_b)
      : interval_(interval), a_(normalisation_a), b_(normalisation_b) {}

  // A fresh detection of `points`: the reference look, and the interval starts again.
  void Start(const cv::Mat& image, const Points& points);
  // A tracked frame: "" if the face is confirmed or not due for confirmation, else why it
  // is lost. `box` is where the detector would put its box for `points`; on confirmation
  // *score (if given) is the detection's score.
  std::string Check(const cv::Mat& image, const Points& points, const FaceBox& box, FaceDetector* detector,
                    double* score = nullptr);

  struct Counts {
    int64_t verifications = 0, verifications_failed = 0, appearance_changes = 0;
  };
  const Counts& counts() const { return counts_; }

  // Where the interval stands, the reference look and the counts, for a tracker's SaveState
  // / RestoreState (framework/core/tracker.h).
  void SaveState(BinaryWriter* out) const;
  void RestoreState(BinaryReader* in);

 private:
  int interval_, a_, b_;
  int frames_since_ = 0;
  cv::Mat reference_patch_;
  Counts counts_;
};

}  // namespace hemiface
