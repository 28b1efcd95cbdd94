#include "framework/geometry/piecewise_affine.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

namespace hemiface {

std::vector<Triangle> DelaunayTriangles(const Points& points) {
  assert(points.rows() >= 3);
  const double min_x = points.col(0).minCoeff(), max_x = points.col(0).maxCoeff();
  const double min_y = points.col(1).minCoeff(), max_y = points.col(1).maxCoeff();
  const double margin = 1.0 + 0.1 * std::max(max_x - min_x, max_y - min_y);
  cv::Subdiv2D subdiv(cv::Rect(static_cast<int>(std::floor(min_x - margin)), static_cast<int>(std::floor(min_y - margin)),
                               static_cast<int>(std::ceil(max_x - min_x + 2 * margin)),
                               static_cast<int>(std::ceil(max_y - min_y + 2 * margin))));
  // Subdiv2D returns, for each point inserted, its vertex (0-3 are its virtual outer
  // vertices); a point at the position of an earlier one gets the earlier one's vertex and
  // adds none, so vertices are mapped back to points by position, never counted.
  std::map<std::pair<float, float>, int> point_at;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const cv::Point2f p(static_cast<float>(points(i, 0)), static_cast<float>(points(i, 1)));
    subdiv.insert(p);
    point_at.emplace(std::make_pair(p.x, p.y), static_cast<int>(i));  // keeps the first
  }
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  std::vector<Triangle> triangles;
  for (const cv::Vec6f& t : list) {
    Triangle triangle;
    bool inside = true;
    for (int k = 0; k < 3 && inside; ++k) {
      const auto found = point_at.find(std::make_pair(t[2 * k], t[2 * k + 1]));
      inside = found != point_at.end();  // not a virtual outer vertex
      if (inside) triangle[static_cast<size_t>(k)] = found->second;
    }
    if (inside) triangles.push_back(triangle);
  }
  std::sort(triangles.begin(), triangles.end());
  return triangles;
}

PiecewiseAffineWarp::PiecewiseAffineWarp(const Points& target, std::vector<Triangle> triangles, cv::Size size)
    : triangles_(std::move(triangles)),
      mask_(size, CV_8U, cv::Scalar(0)),
      triangle_of_pixel_(size, CV_32S, cv::Scalar(-1)),
      barycentric_(size, CV_32FC2, cv::Scalar(0, 0)) {
  for (size_t t = 0; t < triangles_.size(); ++t) {
    const Triangle& tri = triangles_[t];
    const Eigen::Vector2d p0 = target.row(tri[0]).transpose(), p1 = target.row(tri[1]).transpose(),
                          p2 = target.row(tri[2]).transpose();
    const double det = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
    if (std::abs(det) < 1e-12) continue;  // degenerate triangle covers no pixel
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p0.x(), p1.x(), p2.x()}))));
    const int x1 = std::min(size.width - 1, static_cast<int>(std::ceil(std::max({p0.x(), p1.x(), p2.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p0.y(), p1.y(), p2.y()}))));
    const int y1 = std::min(size.height - 1, static_cast<int>(std::ceil(std::max({p0.y(), p1.y(), p2.y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        // Barycentric coordinates of pixel centre (x, y): p = a p0 + b p1 + c p2.
        const double b = ((x - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (y - p0.y())) / det;
        const double c = ((p1.x() - p0.x()) * (y - p0.y()) - (x - p0.x()) * (p1.y() - p0.y())) / det;
        const double a = 1.0 - b - c;
        constexpr double kEdge = -1e-9;  // pixels on a shared edge go to the first triangle
        if (a < kEdge || b < kEdge || c < kEdge || triangle_of_pixel_.at<int>(y, x) >= 0) continue;
        triangle_of_pixel_.at<int>(y, x) = static_cast<int>(t);
        barycentric_.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(a), static_cast<float>(b));
        mask_.at<uchar>(y, x) = 255;
      }
    }
  }
}

void PiecewiseAffineWarp::Maps(const Points& source, cv::Mat* map_x, cv::Mat* map_y) const {
  map_x->create(mask_.size(), CV_32F);
  map_y->create(mask_.size(), CV_32F);
  for (int y = 0; y < mask_.rows; ++y) {
    const int* tri_row = triangle_of_pixel_.ptr<int>(y);
    const cv::Vec2f* bary_row = barycentric_.ptr<cv::Vec2f>(y);
    float* mx = map_x->ptr<float>(y);
    float* my = map_y->ptr<float>(y);
    for (int x = 0; x < mask_.cols; ++x) {
      if (tri_row[x] < 0) {
        mx[x] = my[x] = -1.0f;
        continue;
      }
      const Triangle& tri = triangles_[static_cast<size_t>(tri_row[x])];
      const double a = bary_row[x][0], b = bary_row[x][1], c = 1.0 - a - b;
      mx[x] = static_cast<float>(a * source(tri[0], 0) + b * source(tri[1], 0) + c * source(tri[2], 0));
      my[x] = static_cast<float>(a * source(tri[0], 1) + b * source(tri[1], 1) + c * source(tri[2], 1));
    }
  }
}

cv::Mat PiecewiseAffineWarp::Warp(const cv::Mat& image, const Points& source, int interpolation,
                                  const cv::Scalar& border) const {
  cv::Mat map_x, map_y, warped;
  Maps(source, &map_x, &map_y);
  cv::remap(image, warped, map_x, map_y, interpolation, cv::BORDER_CONSTANT, border);
  warped.setTo(border, mask_ == 0);
  return warped;
}

}  // namespace hemiface
