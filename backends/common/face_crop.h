#pragma once
// The face crop pyramid shared by the model-fitting trackers (AAM, ASM): the image
// resampled by a similarity so that a face, as first estimated, is upright, of a fixed RMS
// size and at the crop's centre, then halved level by level. Models are trained and fitted
// in these crops, so they need not handle scale or in-plane rotation themselves.

#include <Eigen/Core>
#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface {

// The geometry of a crop pyramid for a shape model's mean (centred, unit RMS size, upright).
// Level l is level 0 halved l times; at level l a unit of the model frame is scale(l) px and
// the model frame's origin is at centre(l).
class FaceCropLayout {
 public:
  FaceCropLayout() = default;
  // The crop reaches `margin` unit RMS sizes beyond the mean shape's extent on every side,
  // so a fit that starts 10-20% off still samples real image, not border. requires:
  // reference_size > 0, levels >= 1.
  FaceCropLayout(const Points& unit_mean, double reference_size, int levels, double margin = 0.7);

  int levels() const { return levels_; }
  double reference_size() const { return reference_size_; }
  double scale(int level) const { return reference_size_ / (1 << level); }
  cv::Size size(int level) const { return cv::Size(side0_ >> level, side0_ >> level); }
  Eigen::RowVector2d centre(int level) const {
    const double c = 0.5 * side0_ / (1 << level);
    return Eigen::RowVector2d(c, c);
  }
  // A model frame shape in level `level` crop coordinates.
  Points Place(const Points& unit_shape, int level) const { return (unit_shape * scale(level)).rowwise() + centre(level); }

 private:
  double reference_size_ = 0;
  int levels_ = 0;
  int side0_ = 0;  // a multiple of 2^(levels - 1)
};

// A crop pyramid (CV_32F grey, one Mat per level) and the similarity that made it:
// image = crop_to_image * (x, y, 1) for level 0 crop coordinates.
struct FaceCrop {
  std::vector<cv::Mat> levels;
  cv::Matx23d crop_to_image;

  Points ToImage(const Points& crop_points) const;
  Points ToCrop(const Points& image_points) const;
};

// The crop pyramid of `image` (BGR or grey 8-bit) for a face whose landmarks are about
// `estimate` (image coordinates): the similarity maps `unit_mean` onto `estimate` (least
// squares). Where the crop shrinks the image more than 2x, the covered region is halved
// first (pyrDown) so bilinear sampling does not alias. Borders are replicated.
FaceCrop CropFace(const cv::Mat& image, const Points& unit_mean, const Points& estimate, const FaceCropLayout& layout);

// Bilinear sample of a crop level (CV_32F, one channel) at (x, y), clamped to the level.
inline float SampleBilinear(const cv::Mat& level, double x, double y) {
  const int max_x = level.cols - 1, max_y = level.rows - 1;
  x = std::clamp(x, 0.0, static_cast<double>(max_x));
  y = std::clamp(y, 0.0, static_cast<double>(max_y));
  const int x0 = std::min(static_cast<int>(x), max_x - 1 < 0 ? 0 : max_x - 1);
  const int y0 = std::min(static_cast<int>(y), max_y - 1 < 0 ? 0 : max_y - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = level.ptr<float>(y0);
  const float* r1 = level.ptr<float>(std::min(y0 + 1, max_y));
  const int x1 = std::min(x0 + 1, max_x);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

}  // namespace hemiface
