#include "backends/common/chimeric_face.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <opencv2/imgproc.hpp>
#include <string>

#include "framework/util/errors.h"

namespace hemiface {

std::vector<int> MidlineFitPoints(const LandmarkScheme& scheme) {
  const auto eyes = scheme.regions.find("eyes"), nose = scheme.regions.find("nose");
  std::vector<int> points;
  if (eyes != scheme.regions.end() && nose != scheme.regions.end()) {
    points = eyes->second;
    points.insert(points.end(), nose->second.begin(), nose->second.end());
  } else {
    for (int i = 0; i < scheme.num_points; ++i) points.push_back(i);
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  return points;
}

FaceMidline FitFaceMidline(const Points& landmarks, const LandmarkScheme& scheme) {
  if (landmarks.rows() != scheme.num_points)
    throw Error(ErrorKind::kData, "face midline: " + std::to_string(landmarks.rows()) + " landmarks for the " +
                                      std::to_string(scheme.num_points) + " points of scheme '" + scheme.name + "'");
  if (!landmarks.allFinite()) throw Error(ErrorKind::kData, "face midline: a landmark is not finite");
  std::vector<bool> fit(static_cast<size_t>(scheme.num_points), false);
  for (int i : MidlineFitPoints(scheme)) fit[static_cast<size_t>(i)] = true;
  std::vector<Eigen::Vector2d> centres, vectors;
  for (const MirrorPair& pair : scheme.pairs) {
    if (!fit[static_cast<size_t>(pair.left)] || !fit[static_cast<size_t>(pair.right)]) continue;
    const Eigen::Vector2d l = landmarks.row(pair.left).transpose(), r = landmarks.row(pair.right).transpose();
    centres.push_back((l + r) / 2);
    vectors.push_back(l - r);
  }
  if (vectors.empty()) throw Error(ErrorKind::kData, "face midline: scheme '" + scheme.name + "' has no mirror pair to fit it to");
  for (int m : scheme.midline)
    if (fit[static_cast<size_t>(m)]) centres.push_back(landmarks.row(m).transpose());

  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& c : centres) mean += c;
  mean /= static_cast<double>(centres.size());
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& c : centres) m += 4 * (c - mean) * (c - mean).transpose();
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& u : vectors) {
    m -= u * u.transpose();
    sum += u;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(m);
  FaceMidline midline;
  midline.point = mean;
  midline.normal = eigen.eigenvectors().col(0).normalized();  // the smallest eigenvalue's
  if (midline.normal.dot(sum) < 0) midline.normal = -midline.normal;
  return midline;
}

void MakeChimera(const cv::Mat& image, const FaceMidline& midline, int side, const cv::Rect& region, cv::Mat* out) {
  assert(out != &image && (side == 1 || side == -1));
  if (out->data == image.data) *out = cv::Mat();  // copyTo would copy the image onto itself
  image.copyTo(*out);
  const cv::Rect roi = region & cv::Rect(0, 0, image.cols, image.rows);
  if (roi.empty()) return;
  cv::Mat map_x(roi.size(), CV_32FC1), map_y(roi.size(), CV_32FC1);
  const double nx = midline.normal.x(), ny = midline.normal.y();
  for (int y = 0; y < roi.height; ++y) {
    float* mx = map_x.ptr<float>(y);
    float* my = map_y.ptr<float>(y);
    for (int x = 0; x < roi.width; ++x) {
      const double px = roi.x + x, py = roi.y + y;
      const double d = (px - midline.point.x()) * nx + (py - midline.point.y()) * ny;
      const double move = side * d >= 0 ? 0.0 : 2 * d;
      mx[x] = static_cast<float>(px - move * nx);
      my[x] = static_cast<float>(py - move * ny);
    }
  }
  cv::Mat target = (*out)(roi);
  cv::remap(image, target, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
}

Points CombineChimeras(const Points& face, const Points& kept_left, const Points& kept_right, const LandmarkScheme& scheme) {
  if (face.rows() != scheme.num_points || kept_left.rows() != scheme.num_points || kept_right.rows() != scheme.num_points)
    throw Error(ErrorKind::kData, "chimeras: landmarks are not the " + std::to_string(scheme.num_points) +
                                      " points of scheme '" + scheme.name + "'");
  Points combined = face;
  for (const MirrorPair& pair : scheme.pairs) {
    combined.row(pair.left) = kept_left.row(pair.left);
    combined.row(pair.right) = kept_right.row(pair.right);
  }
  return combined;
}

}  // namespace hemiface
