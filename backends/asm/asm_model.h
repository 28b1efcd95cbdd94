#pragma once
// Active Shape Model (Cootes, Taylor, Cooper & Graham 1995; Cootes & Taylor, "Statistical
// models of appearance", ch. 7): the statistical shape model of backends/common/shape_model and,
// for every landmark at every resolution, a model of the grey-level profile along the
// normal to the shape's contour through it.
//
// Profiles. At level l of the face crop pyramid (backends/common/face_crop.h), the image is
// sampled at p + t n for t = -(k+1) .. k+1 px, p the landmark, n the unit normal of its
// contour (from its two neighbours on the contour); the profile is the 2k+1 central
// differences of those samples, divided by the sum of their absolute values (so it does not
// depend on contrast). Per landmark and level the model keeps the training profiles' mean and
// the inverse of their covariance, shrunk towards its average variance so that it is
// invertible with few training images: S' = (1 - a) S + a (trace S / d) I, a = d / (d + n),
// d = 2k + 1, n the number of training images. A candidate profile g scores its Mahalanobis
// distance (g - mean)^T S'^-1 (g - mean); the search (asm_fitter.h) moves each landmark to
// the best-scoring offset along its normal.
//
// Contours (iBUG 68): jaw 0-16, brows 17-21 and 22-26, nose bridge 27-30, nostrils 31-35
// (open); eyes 36-41 and 42-47, outer lips 48-59, inner lips 60-67 (closed). The nose tip
// (30) takes its normal from 32 and 34, so it searches along the nose, not across it.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "backends/asm/regression_search.h"
#include "backends/common/face_crop.h"
#include "backends/common/face_detector.h"
#include "backends/common/shape_model.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"

namespace hemiface {

struct AsmTrainingOptions {
  ShapeModelOptions shape;       // 98% of the shape variance, +-3 SD
  double reference_size = 40.0;  // RMS size of the mean shape at the finest level, px
  int levels = 3;                // pyramid levels (each half the previous)
  int profile_half_length = 8;   // k: profiles have 2k + 1 values (4, 6, 8 measured: 8 best)
  // How the fitter moves the landmarks (--asm-fitter): "profiles" (Cootes & Taylor's search
  // along the normals, asm_fitter.h) or "regression" (the learnt cascade of
  // regression_search.h, with `regression`; the profiles are still trained, as the tracker's
  // fit-quality yardstick).
  std::string fitter = "profiles";
  RegressionSearchOptions regression;

  bool Check(std::string* error) const;
};

// One resolution of the model: per landmark i, column i of `profile_mean` (d x N) and the
// d x d block i of `profile_inverse_covariance` (d x dN).
struct AsmLevel {
  Eigen::MatrixXf profile_mean;
  Eigen::MatrixXf profile_inverse_covariance;
  // Median and 95th percentile, over the training faces at their true shapes, of the mean
  // Mahalanobis distance of their profiles: the yardstick of the tracker's loss rule.
  double distance_median = 0, distance_p95 = 0;
};

// The two neighbours on its contour that give a landmark's normal: normal of (next - previous).
struct ContourNeighbours {
  int previous = -1, next = -1;
};

class AsmModel {
 public:
  // `images` BGR or grey 8-bit, `shapes` their landmarks (0-based), `box_relation` the face
  // detector's relation measured on the same images, `detections` (search "regression"
  // only; empty or one per image) the detector's box on each image where it found the face.
  // Throws Error(kData) for too few or bad shapes or a scheme without a contour table (only
  // iBUG 68 has one), Error(kUsage) for bad options. `progress` hears the regression's stages.
  static AsmModel Train(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                        const LandmarkScheme& scheme, const FaceBoxRelation& box_relation,
                        const AsmTrainingOptions& options = AsmTrainingOptions(),
                        const std::vector<std::optional<FaceBox>>& detections = {},
                        const std::function<void(const std::string&)>& progress = {});

  const std::string& scheme_name() const { return shape_.scheme_name(); }
  const ShapeModel& shape_model() const { return shape_; }
  const std::vector<AsmLevel>& levels() const { return levels_; }
  const std::vector<ContourNeighbours>& neighbours() const { return neighbours_; }
  const FaceBoxRelation& box_relation() const { return box_relation_; }
  const FaceCropLayout& crop_layout() const { return crop_layout_; }
  int profile_half_length() const { return profile_half_length_; }
  int profile_length() const { return 2 * profile_half_length_ + 1; }
  int num_training_images() const { return num_training_images_; }
  // The learnt search, or null for a model searched along its profiles.
  const RegressionSearch* regression() const { return regression_ ? &*regression_ : nullptr; }
  // The tracker's yardstick for a fit's profile distance (finest level): the 95th percentile
  // of what this model's search typically leaves. For the profile search, the training
  // faces' distance at their true shapes (levels()[0].distance_p95). For the learnt search,
  // whose fits sit about a pixel from where sharp person-specific profiles peak, the distance
  // at its fits on faces it was not trained on: a cascade trained on 4 of every 5 training
  // images fits the 5th (index % 5 == 4) from its box and near starts (as training starts
  // them); the 95th percentile of those fits' distances, and at least the truth's.
  double distance_reference() const { return regression_ ? regression_fit_distance_p95_ : levels_[0].distance_p95; }

  // The crop pyramid of `image` for a face whose landmarks are about `estimate` (image
  // coordinates).
  FaceCrop Crop(const cv::Mat& image, const Points& estimate) const;

  // Unit normals (N x 2) of `shape`'s contours at each landmark.
  Eigen::Matrix<double, Eigen::Dynamic, 2> Normals(const Points& shape) const;

  // The derivative profile of `length` values centred on `point` along `normal` in a crop
  // level (CV_32F), not normalised: value j is I(p + (t+1) n) - I(p + (t-1) n), t = j - length/2.
  static void SampleProfile(const cv::Mat& level, const Eigen::RowVector2d& point, const Eigen::RowVector2d& normal,
                            int length, float* out);

  // The Mahalanobis distance of the `profile_length()` values at `profile` (not yet
  // normalised; normalised here) to landmark `point`'s model at `level`.
  double Distance(int level, int point, const float* profile) const;

  // The mean over landmarks of Distance for the profiles of `shape` (crop coordinates of
  // `level`) in `level_image`, that level of a crop pyramid: the profile fit quality.
  double MeanDistance(const cv::Mat& level_image, int level, const Points& shape) const;
  // The same at the finest level for `shape` in image coordinates (the crop made around it);
  // infinity for a shape with a non-finite coordinate.
  double ImageDistance(const cv::Mat& image, const Points& shape) const;

  // File: magic "hemiface-asm-model", format version, scheme, sizes and options, then the
  // shape model, box relation, contour neighbours and every level; from version 2 the search
  // (0 profiles, 1 regression, and then the cascade and distance_reference()). Version 1 files (profiles only) still
  // load. Save throws
  // Error(kOutput); Load throws Error(kModel) naming the problem (magic, version, scheme,
  // truncation, sizes).
  void Save(const std::string& path) const;
  static AsmModel Load(const std::string& path, const std::string& expected_scheme);
  void Save(std::ostream& out) const;
  static AsmModel Load(std::istream& in, const std::string& expected_scheme);

 private:
  // distance_reference() of the learnt search (see there), measured before it is trained on all.
  double RegressionFitDistance(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                               const std::vector<std::optional<FaceBox>>& boxes, const RegressionSearchOptions& options,
                               const std::function<void(const std::string&)>& progress) const;

  ShapeModel shape_;
  std::vector<ContourNeighbours> neighbours_;
  FaceBoxRelation box_relation_;
  FaceCropLayout crop_layout_;
  int profile_half_length_ = 8;
  int num_training_images_ = 0;
  std::vector<AsmLevel> levels_;
  std::optional<RegressionSearch> regression_;
  double regression_fit_distance_p95_ = 0;
};

// The contour neighbours of the iBUG 68 markup (see the file comment).
std::vector<ContourNeighbours> IBug68ContourNeighbours();

}  // namespace hemiface
