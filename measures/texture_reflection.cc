#include "measures/texture_reflection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "framework/geometry/piecewise_affine.h"
#include "framework/util/errors.h"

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
        left_triangle_.push_back(warp_.triangle_of_pixel().at<int>(y, x));
        right_triangle_.push_back(warp_.triangle_of_pixel().at<int>(y, mirror_x));
        pixel_region_.push_back(region_of_point[static_cast<size_t>(NearestPoint(x, y))]);
      }
    }
  }

  std::vector<std::string> ColumnNames() const override {
    std::vector<std::string> names = {"texture_asym_mean", "texture_asym_median"};
    for (const std::string& r : region_names_) names.push_back("texture_asym_" + r);
    if (options_.pose_masked) names.push_back("texture_pairs_used");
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
    if (options_.pose_masked) {
      if (!track.pose || !track.pose->success || track.pose->excluded) {
        result.message = track.pose ? track.pose->message : "no head pose";
        return result;
      }
      MarkFacingTriangles(track.pose->points_mm);
    }
    warp_.Maps(track.landmarks.points, &map_x_, &map_y_);
    cv::remap(frame.image, colour_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::cvtColor(colour_, grey_, cv::COLOR_BGR2GRAY);
    const uchar* g = grey_.ptr<uchar>(0);
    double left_mean = 0, right_mean = 0;
    size_t compared = 0;
    for (size_t k = 0; k < left_pixels_.size(); ++k) compared += Compared(k) ? 1 : 0;
    if (compared == 0) {
      result.message = "no part of the face faces the camera within the surface angle limit";
      return result;
    }
    if (options_.equalise_halves) {
      for (size_t k = 0; k < left_pixels_.size(); ++k) {
        if (!Compared(k)) continue;
        left_mean += g[left_pixels_[k]];
        right_mean += g[right_pixels_[k]];
      }
      left_mean /= static_cast<double>(compared);
      right_mean /= static_cast<double>(compared);
    }
    differences_.clear();
    std::vector<double> region_sum(region_names_.size(), 0.0), region_count(region_names_.size(), 0.0);
    double sum = 0;
    for (size_t k = 0; k < left_pixels_.size(); ++k) {
      if (!Compared(k)) continue;
      const double d = std::abs((g[left_pixels_[k]] - left_mean) - (g[right_pixels_[k]] - right_mean));
      differences_.push_back(d);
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
    if (options_.pose_masked) result.values.push_back(static_cast<double>(compared) / static_cast<double>(left_pixels_.size()));
    result.valid = true;
    return result;
  }

  nlohmann::json Describe() const override {
    return {{"pixels_per_iod", options_.pixels_per_iod},
            {"equalise_halves", options_.equalise_halves},
            {"pose_masked", options_.pose_masked},
            {"max_surface_angle_deg", options_.pose_masked ? nlohmann::json(options_.max_surface_angle_deg) : nlohmann::json()},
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

  // facing_[t]: triangle t of the layout faces the camera within the limit, its corners taken
  // from `points_mm` (camera frame). Its outward normal's sign comes from its winding in the
  // canvas (x right, y down, like the image of a frontal face, whose outward normal is -z).
  void MarkFacingTriangles(const Points3& points_mm) {
    const std::vector<Triangle>& triangles = warp_.triangles();
    const double min_cos = std::cos(options_.max_surface_angle_deg * 3.14159265358979323846 / 180.0);
    facing_.assign(triangles.size(), 0);
    for (size_t t = 0; t < triangles.size(); ++t) {
      const Triangle& tri = triangles[t];
      const Eigen::Vector2d a = target_.row(tri[0]), b = target_.row(tri[1]), c = target_.row(tri[2]);
      const double winding = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      const Eigen::Vector3d p0 = points_mm.row(tri[0]), p1 = points_mm.row(tri[1]), p2 = points_mm.row(tri[2]);
      const Eigen::Vector3d normal = (p1 - p0).cross(p2 - p0), centroid = (p0 + p1 + p2) / 3;
      if (normal.norm() == 0 || centroid.norm() == 0) continue;
      // The normal n = (p1 - p0) x (p2 - p0) has z = winding's sign for a frontal face; the
      // outward normal is -sign(winding) n, and facing means it points against the ray.
      const double cos_angle = (winding > 0 ? 1 : -1) * normal.dot(centroid) / (normal.norm() * centroid.norm());
      facing_[t] = cos_angle >= min_cos ? 1 : 0;
    }
  }

  // Mirror pair k is compared: always without the pose mask, else when both its triangles face the camera.
  bool Compared(size_t k) const {
    return !options_.pose_masked || (facing_[static_cast<size_t>(left_triangle_[k])] && facing_[static_cast<size_t>(right_triangle_[k])]);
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
  std::vector<int> left_triangle_, right_triangle_;  // the layout's triangle of each pixel of a pair
  std::vector<char> facing_;                          // per triangle, this frame (pose_masked)
  cv::Mat map_x_, map_y_, colour_, grey_;
  std::vector<double> differences_;
};

}  // namespace

bool TextureReflectionOptions::Check(std::string* error) const {
  if (pixels_per_iod < 8 || pixels_per_iod > 512) {
    if (error) *error = "texture: pixels_per_iod must be in [8, 512], got " + std::to_string(pixels_per_iod);
    return false;
  }
  if (!(max_surface_angle_deg > 0 && max_surface_angle_deg <= 90)) {
    if (error) *error = "texture: the surface angle limit must be in (0, 90] degrees";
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
