#pragma once
// A z-buffer rasteriser for triangle meshes (the 3-D phantoms): which triangle is nearest
// the camera at each pixel, with perspective-correct barycentric coordinates, so that any
// per-vertex value (e.g. where the vertex lies in a photo) can be interpolated across it.
// Pixel centres are at integer coordinates, as landmarks are.

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "framework/geometry/head_pose.h"
#include "framework/geometry/landmarks.h"
#include "framework/pose/face_model_3d.h"

namespace hemiface {

struct MeshRaster {
  cv::Mat depth;        // CV_32F: z (mm) of the nearest surface; +inf where there is none
  cv::Mat triangle;     // CV_32S: its triangle, -1 where there is none
  cv::Mat barycentric;  // CV_32FC2: weights of the triangle's corners 0 and 1 (corner 2: 1 - a - b)
};

// Each camera-frame point's pixel. requires: every z > 0.
Points ProjectPoints(const Camera& camera, const Points3& camera_points);

// Rasterises `triangles` over `camera_points` (camera frame, mm, in front of the camera) into
// an image of `size`. Triangles seen from behind (clockwise in the image, for triangles
// counter-clockwise seen from outside the surface) are skipped when `cull_back_faces`.
MeshRaster RasteriseMesh(const Points3& camera_points, const std::vector<std::array<int, 3>>& triangles, const Camera& camera,
                         cv::Size size, bool cull_back_faces = true);

// Whether a camera-frame point is seen: inside the image and no nearer than the raster's
// surface at its pixel by more than `tolerance_mm` (a vertex of the surface itself is seen).
bool PointVisible(const MeshRaster& raster, const Camera& camera, const Eigen::Vector3d& point, double tolerance_mm = 1.0);

}  // namespace hemiface
