#include "backends/common/track_checks.h"

#include <cmath>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/geometry/procrustes.h"

namespace hemiface {
namespace {

constexpr double kMaxSizeChange = 1.3;
constexpr double kMinRmsSize = 8.0;
constexpr int kPatchSize = 32;

}  // namespace

std::string ImplausibleTrack(const Points& points, const Points& previous, cv::Size size) {
  if (!points.allFinite()) return "lost track: landmarks not finite";
  const Eigen::Vector2d c = Centroid(points);
  const double rms = RmsSize(points);
  const Eigen::Vector2d previous_c = Centroid(previous);
  const double previous_rms = RmsSize(previous);
  if (c.x() < 0 || c.y() < 0 || c.x() >= size.width || c.y() >= size.height) return "lost track: face left the image";
  if (rms < kMinRmsSize) return "lost track: face too small";
  if (rms > previous_rms * kMaxSizeChange || rms * kMaxSizeChange < previous_rms) return "lost track: face size jumped";
  if ((c - previous_c).norm() > previous_rms) return "lost track: face position jumped";
  return "";
}

cv::Mat FacePatch(const cv::Mat& image, const Points& points, int a, int b) {
  const Eigen::Vector2d c = Centroid(points);
  const Eigen::Vector2d axis = (points.row(b) - points.row(a)).transpose();
  const double angle = std::atan2(axis.y(), axis.x());
  // Patch pixels per image pixel: the patch spans +-2.2 RMS sizes around the centroid.
  const double scale = kPatchSize / (4.4 * RmsSize(points));
  const double ca = scale * std::cos(-angle), sa = scale * std::sin(-angle);
  const cv::Matx23d patch_from_image(ca, -sa, kPatchSize / 2.0 - (ca * c.x() - sa * c.y()),
                                     sa, ca, kPatchSize / 2.0 - (sa * c.x() + ca * c.y()));
  cv::Mat warped, grey, patch;
  cv::warpAffine(image, warped, patch_from_image, cv::Size(kPatchSize, kPatchSize), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (warped.channels() == 3) {
    cv::cvtColor(warped, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = warped;
  }
  grey.convertTo(patch, CV_32F);
  patch -= cv::mean(patch)[0];
  const double norm = cv::norm(patch);
  if (norm > 1e-6) patch /= norm;
  return patch;
}

void FaceConfirmation::Start(const cv::Mat& image, const Points& points) {
  frames_since_ = 0;
  reference_patch_ = FacePatch(image, points, a_, b_);
}

std::string FaceConfirmation::Check(const cv::Mat& image, const Points& points, const FaceBox& box, FaceDetector* detector,
                                    double* score) {
  constexpr double kConfirmIoU = 0.3;
  cv::Mat patch = FacePatch(image, points, a_, b_);
  const bool changed = patch.dot(reference_patch_) < kMinPatchSimilarity;
  if (changed) ++counts_.appearance_changes;
  if (++frames_since_ < interval_ && !changed) return "";
  frames_since_ = 0;
  ++counts_.verifications;
  if (detector->Confirm(image, box, kConfirmIoU, score)) {
    reference_patch_ = std::move(patch);
    return "";
  }
  ++counts_.verifications_failed;
  return changed ? "lost track: the face changed and was not re-detected" : "lost track: no face found at the tracked position";
}

void FaceConfirmation::SaveState(BinaryWriter* out) const {
  out->Value<int32_t>(frames_since_);
  // The reference patch (32 x 32 float, or none before the first detection) as a matrix.
  // cv2eigen converts an empty Mat (CV_8U) into its fixed-size view of `patch` and fails
  // OpenCV's assertion: none is written as 0 x 0.
  Eigen::MatrixXf patch;
  if (!reference_patch_.empty()) cv::cv2eigen(reference_patch_, patch);
  out->Matrix(patch);
  out->Value(counts_);
}

void FaceConfirmation::RestoreState(BinaryReader* in) {
  frames_since_ = in->Value<int32_t>("frames since the confirmation");
  const Eigen::MatrixXf patch = in->Matrix<float>("reference patch", -1, -1, 1 << 20);
  reference_patch_ = cv::Mat();
  if (patch.size() > 0) cv::eigen2cv(patch, reference_patch_);
  counts_ = in->Value<Counts>("confirmation counts");
}

}  // namespace hemiface
