#include "backends/common/face_crop.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "framework/geometry/procrustes.h"

namespace hemiface {
namespace {

Points Apply(const cv::Matx23d& m, const Points& p) {
  Points out(p.rows(), 2);
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    out(i, 0) = m(0, 0) * p(i, 0) + m(0, 1) * p(i, 1) + m(0, 2);
    out(i, 1) = m(1, 0) * p(i, 0) + m(1, 1) * p(i, 1) + m(1, 2);
  }
  return out;
}

}  // namespace

FaceCropLayout::FaceCropLayout(const Points& unit_mean, double reference_size, int levels, double margin)
    : reference_size_(reference_size), levels_(levels) {
  assert(reference_size > 0 && levels >= 1);
  const double extent = std::max(unit_mean.cwiseAbs().maxCoeff(), 1.0) + margin;
  const int divisor = 1 << (levels - 1);
  side0_ = divisor * static_cast<int>(std::ceil(2 * extent * reference_size / divisor));
}

Points FaceCrop::ToImage(const Points& crop_points) const { return Apply(crop_to_image, crop_points); }

Points FaceCrop::ToCrop(const Points& image_points) const {
  cv::Matx23d inverse;
  cv::invertAffineTransform(crop_to_image, inverse);
  return Apply(inverse, image_points);
}

FaceCrop CropFace(const cv::Mat& image, const Points& unit_mean, const Points& estimate, const FaceCropLayout& layout) {
  const ProcrustesResult pose = AlignProcrustes(unit_mean, estimate, {}, SimilarityOptions());
  const double scale0 = layout.scale(0);
  const Eigen::Vector2d centre = layout.centre(0).transpose();
  const cv::Size size0 = layout.size(0);
  // image = pose.scale R (crop - centre) / scale0 + t
  const Eigen::Matrix2d a = pose.rotation * (pose.scale / scale0);
  const Eigen::Vector2d b = pose.translation - a * centre;
  FaceCrop crop;
  crop.crop_to_image = cv::Matx23d(a(0, 0), a(0, 1), b.x(), a(1, 0), a(1, 1), b.y());

  // Image pixels per crop pixel; above 2 the image is halved first so bilinear sampling
  // does not alias.
  const double step = pose.scale / scale0;
  int halvings = 0;
  while (step / std::pow(2.0, halvings + 1) >= 1.0 && halvings < 6) ++halvings;
  cv::Mat grey;
  cv::Matx23d source_from_crop = crop.crop_to_image;
  if (halvings > 0) {
    // Only the region the crop covers is halved.
    const Points corners =
        Apply(crop.crop_to_image, (Points(4, 2) << 0, 0, size0.width, 0, 0, size0.height, size0.width, size0.height).finished());
    const int pad = 1 << (halvings + 1);
    cv::Rect roi(static_cast<int>(std::floor(corners.col(0).minCoeff())) - pad,
                 static_cast<int>(std::floor(corners.col(1).minCoeff())) - pad, 0, 0);
    roi.width = static_cast<int>(std::ceil(corners.col(0).maxCoeff())) + pad - roi.x;
    roi.height = static_cast<int>(std::ceil(corners.col(1).maxCoeff())) + pad - roi.y;
    roi &= cv::Rect(0, 0, image.cols, image.rows);
    if (roi.width >= 2 && roi.height >= 2) {
      cv::Mat region = image(roi);
      if (region.channels() == 3) {
        cv::cvtColor(region, grey, cv::COLOR_BGR2GRAY);
      } else {
        grey = region.clone();
      }
      for (int h = 0; h < halvings; ++h) cv::pyrDown(grey, grey);
      const double f = std::pow(0.5, halvings);
      source_from_crop = cv::Matx23d(a(0, 0) * f, a(0, 1) * f, (b.x() - roi.x) * f, a(1, 0) * f, a(1, 1) * f, (b.y() - roi.y) * f);
    } else {
      halvings = 0;
    }
  }
  if (halvings == 0) {
    if (image.channels() == 3) {
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    } else {
      grey = image;
    }
  }
  cv::Mat warped;
  cv::warpAffine(grey, warped, source_from_crop, size0, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  crop.levels.resize(static_cast<size_t>(layout.levels()));
  warped.convertTo(crop.levels[0], CV_32F);
  for (int l = 1; l < layout.levels(); ++l)
    cv::pyrDown(crop.levels[static_cast<size_t>(l - 1)], crop.levels[static_cast<size_t>(l)], layout.size(l));
  return crop;
}

}  // namespace hemiface
