#pragma once
// Keyframe selection (the MSc report's rule): walk the video and keep a frame when its
// distance to the last kept frame exceeds a tolerance; the tolerance is searched so that
// about the requested number of frames is kept. Used to pick frames to annotate for a
// person-specific model.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace hemiface {

// The small grey thumbnail frames are compared by (width kThumbnailWidth, aspect kept).
constexpr int kThumbnailWidth = 64;
cv::Mat KeyframeThumbnail(const cv::Mat& bgr_image);

// Mean absolute grey-level difference of two thumbnails (0-255).
double ThumbnailDistance(const cv::Mat& a, const cv::Mat& b);

// Frame 0 and every frame farther than `tolerance` from the last kept one.
std::vector<int64_t> SelectKeyframes(const std::vector<cv::Mat>& thumbnails, double tolerance);

struct KeyframeSelection {
  std::vector<int64_t> frames;
  double tolerance = 0;
};

// The tolerance (bisection over [0, largest distance]) whose selection size is closest to
// `count`, ties to the smaller tolerance. requires: count >= 1, thumbnails non-empty.
KeyframeSelection SelectAboutKeyframes(const std::vector<cv::Mat>& thumbnails, int count);

// `count` frames evenly spaced over `num_frames` (frame round(i (num_frames - 1) / (count - 1))
// for i = 0..count-1: the first and the last included), or all of them when count >=
// num_frames. For videos where the report's rule is led by head motion rather than by
// expression (a pan changes every pixel, a smile few). requires: count >= 1, num_frames >= 1.
std::vector<int64_t> EvenlySpacedFrames(int64_t num_frames, int count);

}  // namespace hemiface
