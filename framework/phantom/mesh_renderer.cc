#include "framework/phantom/mesh_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hemiface {

Points ProjectPoints(const Camera& camera, const Points3& camera_points) {
  Points projected(camera_points.rows(), 2);
  for (Eigen::Index i = 0; i < camera_points.rows(); ++i)
    projected.row(i) = camera.Project(camera_points.row(i).transpose()).transpose();
  return projected;
}

MeshRaster RasteriseMesh(const Points3& camera_points, const std::vector<std::array<int, 3>>& triangles, const Camera& camera,
                         cv::Size size, bool cull_back_faces) {
  MeshRaster raster;
  raster.depth = cv::Mat(size, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  raster.triangle = cv::Mat(size, CV_32S, cv::Scalar(-1));
  raster.barycentric = cv::Mat(size, CV_32FC2, cv::Scalar(0, 0));
  const Points p = ProjectPoints(camera, camera_points);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const Eigen::Vector2d a = p.row(tri[0]), b = p.row(tri[1]), c = p.row(tri[2]);
    const double za = camera_points(tri[0], 2), zb = camera_points(tri[1], 2), zc = camera_points(tri[2], 2);
    if (!(za > 0 && zb > 0 && zc > 0)) continue;
    // Signed area in the image (x right, y down): negative for a counter-clockwise triangle
    // of a surface seen from outside. Cull the others.
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area == 0 || (cull_back_faces && area > 0)) continue;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(size.width - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(size.height - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
    const double inv_area = 1.0 / area;
    for (int y = y0; y <= y1; ++y) {
      float* depth = raster.depth.ptr<float>(y);
      int* id = raster.triangle.ptr<int>(y);
      cv::Vec2f* bary = raster.barycentric.ptr<cv::Vec2f>(y);
      for (int x = x0; x <= x1; ++x) {
        // Screen-space barycentrics (edge functions over the signed area).
        const double la = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) * inv_area;
        const double lb = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) * inv_area;
        const double lc = 1.0 - la - lb;
        if (la < 0 || lb < 0 || lc < 0) continue;
        // Perspective-correct: 1/z is linear in the image.
        const double wa = la / za, wb = lb / zb, wc = lc / zc, w = wa + wb + wc;
        const double z = 1.0 / w;
        if (z >= depth[x]) continue;
        depth[x] = static_cast<float>(z);
        id[x] = static_cast<int>(t);
        bary[x] = cv::Vec2f(static_cast<float>(wa / w), static_cast<float>(wb / w));
      }
    }
  }
  return raster;
}

bool PointVisible(const MeshRaster& raster, const Camera& camera, const Eigen::Vector3d& point, double tolerance_mm) {
  if (!(point.z() > 0)) return false;
  const Eigen::Vector2d p = camera.Project(point);
  const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
  if (x < 0 || y < 0 || x >= raster.depth.cols || y >= raster.depth.rows) return false;
  return point.z() <= raster.depth.at<float>(y, x) + tolerance_mm;
}

}  // namespace hemiface
