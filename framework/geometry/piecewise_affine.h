#pragma once
// Piecewise-affine warping over a triangulation of landmarks: used by the texture measure
// (frame -> canonical frontal frame), the phantom generator (neutral face -> expression)
// and, later, appearance models.

#include <array>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface {

using Triangle = std::array<int, 3>;

// Delaunay triangulation of `points` (indices into points). requires >= 3 points, not all
// on one line. Deterministic for the same input. Points at the same position (as float, e.g.
// the inner lips of a closed mouth in a 300-W annotation) are triangulated once, as the
// first of them; the others are in no triangle.
std::vector<Triangle> DelaunayTriangles(const Points& points);

// An output layout: `target` points in output pixel coordinates, triangles over them, and
// the output size. Pixels are assigned to triangles once (barycentric coordinates kept), so
// warping many images into the same layout costs one remap each.
class PiecewiseAffineWarp {
 public:
  PiecewiseAffineWarp() = default;  // an empty layout (no pixels)
  // requires: every triangle index < target.rows().
  PiecewiseAffineWarp(const Points& target, std::vector<Triangle> triangles, cv::Size size);

  // CV_8U, 255 where a triangle covers the pixel, 0 elsewhere.
  const cv::Mat& mask() const { return mask_; }
  // CV_32S, the triangle of each pixel or -1.
  const cv::Mat& triangle_of_pixel() const { return triangle_of_pixel_; }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  // CV_32FC2, the barycentric (a, b) of each covered pixel in its triangle; c = 1 - a - b.
  const cv::Mat& barycentric() const { return barycentric_; }
  cv::Size size() const { return mask_.size(); }

  // Backward maps (CV_32F) for cv::remap: output pixel p in triangle T with barycentric
  // coordinates (a, b, c) samples a*source[T0] + b*source[T1] + c*source[T2]. Pixels outside
  // every triangle map to (-1, -1). requires: source.rows() == target.rows().
  void Maps(const Points& source, cv::Mat* map_x, cv::Mat* map_y) const;

  // `image` (whose landmarks are `source`) warped into this layout; outside the mask the
  // result is `border`. Thread safe (const).
  cv::Mat Warp(const cv::Mat& image, const Points& source, int interpolation = cv::INTER_LINEAR,
               const cv::Scalar& border = cv::Scalar()) const;

 private:
  std::vector<Triangle> triangles_;
  cv::Mat mask_;
  cv::Mat triangle_of_pixel_;
  cv::Mat barycentric_;  // CV_32FC2: (a, b) of each covered pixel; c = 1 - a - b
};

}  // namespace hemiface
