#include "measures/texture_reflection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "framework/errors.h"
#include "framework/piecewise_affine.h"

namespace hemiface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Pixels whose reflection lies within this distance of a reference point count as symmetric.
constexpr double kSymmetryTolerance = 1e-6;

bool IsMirrorSymmetric(const LandmarkScheme& scheme) {
  const Points& r = scheme.reference_shape;
  for (const MirrorPair& p : scheme.pairs)
    if (std::abs(r(p.left, 0) + r(p.right, 0)) > kSymmetryTolerance || std::abs(r(p.left, 1) - r(p.right, 1)) > kSymmetryTolerance)
      return false;
  for (int m : scheme.midline)
    if (std::abs(r(m, 0)) > kSymmetryTolerance) return false;
  return true;
}

class TextureReflectionImpl final : public Measure {
 public:
  TextureReflectionImpl(const TextureReflectionOptions& options, const LandmarkScheme& scheme)
      : options_(options),
        side_(2 * options.pixels_per_iod),
        target_(Canonical(scheme.reference_shape, options.pixels_per_iod, side_)),
        warp_(target_, DelaunayTriangles(target_), cv::Size(side_, side_)),
        region_names_(scheme.RegionNames()) {
    // The subject's left half is the canvas's right half (x > centre), as in the image.
    std::vector<int> region_of_point(static_cast<size_t>(scheme.num_points), -1);
    for (size_t r = 0; r < region_names_.size(); ++r)
      for (int i : scheme.regions.at(region_names_[r])) region_of_point[static_cast<size_t>(i)] = static_cast<int>(r);
    const cv::Mat& mask = warp_.mask();
    for (int y = 0; y < side_; ++y) {
      for (int x = side_ / 2; x < side_; ++x) {
        const int mirror_x = side_ - 1 - x;
        if (!mask.at<uchar>(y, x) || !mask.at<uchar>(y, mirror_x)) continue;
        left_pixels_.push_back(y * side_ + x);
        right_pixels_.push_back(y * side_ + mirror_x);
        pixel_region_.push_back(region_of_point[static_cast<size_t>(NearestPoint(x, y))]);
      }
    }
  }

  std::vector<std::string> ColumnNames() const override {
    std::vector<std::string> names = {"texture_asym_mean", "texture_asym_median"};
    for (const std::string& r : region_names_) names.push_back("texture_asym_" + r);
    return names;
  }

  MeasureResult Compute(const Frame& frame, const TrackResult& track) override {
    MeasureResult result;
    if (!track.success) {
      result.message = "no landmarks";
      return result;
    }
    if (frame.image.empty() || frame.image.type() != CV_8UC3) {
      result.message = "no image";
      return result;
    }
    warp_.Maps(track.landmarks.points, &map_x_, &map_y_);
    cv::remap(frame.image, colour_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::cvtColor(colour_, grey_, cv::COLOR_BGR2GRAY);
    const uchar* g = grey_.ptr<uchar>(0);
    double left_mean = 0, right_mean = 0;
    if (options_.equalise_halves) {
      for (size_t k = 0; k < left_pixels_.size(); ++k) {
        left_mean += g[left_pixels_[k]];
        right_mean += g[right_pixels_[k]];
      }
      left_mean /= static_cast<double>(left_pixels_.size());
      right_mean /= static_cast<double>(right_pixels_.size());
    }
    differences_.resize(left_pixels_.size());
    std::vector<double> region_sum(region_names_.size(), 0.0), region_count(region_names_.size(), 0.0);
    double sum = 0;
    for (size_t k = 0; k < left_pixels_.size(); ++k) {
      const double d = std::abs((g[left_pixels_[k]] - left_mean) - (g[right_pixels_[k]] - right_mean));
      differences_[k] = d;
      sum += d;
      if (pixel_region_[k] >= 0) {
        region_sum[static_cast<size_t>(pixel_region_[k])] += d;
        region_count[static_cast<size_t>(pixel_region_[k])] += 1;
      }
    }
    const size_t middle = differences_.size() / 2;
    std::nth_element(differences_.begin(), differences_.begin() + static_cast<std::ptrdiff_t>(middle), differences_.end());
    double median = differences_[middle];
    if (differences_.size() % 2 == 0) {
      median = 0.5 * (median + *std::max_element(differences_.begin(), differences_.begin() + static_cast<std::ptrdiff_t>(middle)));
    }
    result.values = {sum / static_cast<double>(differences_.size()), median};
    for (size_t r = 0; r < region_names_.size(); ++r)
      result.values.push_back(region_count[r] > 0 ? region_sum[r] / region_count[r] : kNaN);
    result.valid = true;
    return result;
  }

  nlohmann::json Describe() const override {
    return {{"pixels_per_iod", options_.pixels_per_iod},
            {"equalise_halves", options_.equalise_halves},
            {"canvas", {side_, side_}},
            {"triangles", warp_.triangles().size()},
            {"mirror_pixel_pairs", left_pixels_.size()},
            {"units", "grey levels (0-255)"}};
  }

 private:
  // The reference shape in canvas pixels, its midline on the canvas's centre line.
  static Points Canonical(const Points& reference, int pixels_per_iod, int side) {
    Points target = reference * static_cast<double>(pixels_per_iod);
    target.col(0).array() += 0.5 * (side - 1);
    target.col(1).array() += 0.5 * side;
    return target;
  }

  int NearestPoint(int x, int y) const {
    Eigen::Index best = 0;
    (target_.rowwise() - Eigen::RowVector2d(x, y)).rowwise().squaredNorm().minCoeff(&best);
    return static_cast<int>(best);
  }

  TextureReflectionOptions options_;
  int side_;
  Points target_;
  PiecewiseAffineWarp warp_;
  std::vector<std::string> region_names_;
  std::vector<int> left_pixels_, right_pixels_, pixel_region_;
  cv::Mat map_x_, map_y_, colour_, grey_;
  std::vector<double> differences_;
};

}  // namespace

bool TextureReflectionOptions::Check(std::string* error) const {
  if (pixels_per_iod < 8 || pixels_per_iod > 512) {
    if (error) *error = "texture: pixels_per_iod must be in [8, 512], got " + std::to_string(pixels_per_iod);
    return false;
  }
  return true;
}

std::unique_ptr<Measure> CreateTextureReflection(const TextureReflectionOptions& options, const LandmarkScheme& scheme) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (scheme.reference_shape.rows() != scheme.num_points)
    throw Error(ErrorKind::kUsage, "texture: scheme '" + scheme.name + "' has no reference_shape");
  if (!IsMirrorSymmetric(scheme))
    throw Error(ErrorKind::kUsage, "texture: the reference_shape of scheme '" + scheme.name + "' is not mirror-symmetric");
  return std::make_unique<TextureReflectionImpl>(options, scheme);
}

}  // namespace hemiface
