#pragma once
// Active Appearance Model (Cootes, Edwards & Taylor 1998; Matthews & Baker 2004): the
// statistical shape model of backends/common/shape_model, a grey-level texture model over the
// shape-free face (piecewise-affine warp to the mean shape, each texture normalised to zero
// mean and unit variance, PCA), and the combined appearance model (PCA of shape parameters,
// weighted to the texture's units, concatenated with texture parameters), at several
// resolutions.
//
// Frames. The shape model works in a unit frame (centred, unit RMS size). Fitting works in
// a face crop: the image resampled by a similarity so that the face (as first estimated)
// has RMS size `reference_size` px, upright, at the crop's centre; level l of the pyramid is
// that crop halved l times. At level l the reference (mean) shape s0 is the unit mean scaled
// by reference_size / 2^l and placed at the crop centre; textures are sampled over s0's
// triangulation.

#include <Eigen/Core>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "backends/common/face_crop.h"
#include "backends/common/face_detector.h"
#include "backends/common/shape_model.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"
#include "framework/geometry/piecewise_affine.h"

namespace hemiface {

struct AamTrainingOptions {
  ShapeModelOptions shape;                // 98% of the shape variance, +-3 SD
  double texture_variance_kept = 0.8;     // share of the texture variance the modes keep
  double combined_variance_kept = 0.98;   // share of the combined parameters' variance kept
  double reference_size = 30.0;           // RMS size of the mean shape at the finest level, px
  int levels = 3;                         // pyramid levels (each half the previous)
  // Regression fitter training (Cootes): each parameter of this many training faces (a
  // random subset when there are more) is displaced by +-0.5 and +-1 of its range; 0: no
  // regression fitter.
  int regression_images = 100;
  uint64_t seed = 1;
  // What the texture is made of (--aam-features): "grey" (the crop's grey levels) or "igo"
  // (image gradient orientations, Tzimiropoulos et al. 2012: per pixel the cosine and sine
  // of the gradient's direction after a Gaussian of 1 px, 2 channels, so that the texture
  // does not depend on lighting or skin tone, only on where edges run).
  std::string features = "grey";

  bool Check(std::string* error) const;
};

// One resolution of the model.
struct AamLevel {
  double scale = 0;                 // crop px per unit of the shape model frame
  Points reference;                 // s0: the mean shape in this level's crop coordinates
  cv::Size crop_size;               // the level's crop
  PiecewiseAffineWarp layout;       // over `reference`
  std::vector<int> pixel_index;     // crop offsets (y * width + x) of the texture pixels, row-major
  Eigen::VectorXf texture_mean;     // A0, over the texture pixels of every channel in turn (normalised units)
  Eigen::MatrixXf texture_modes;    // orthonormal columns
  Eigen::VectorXf texture_variances;
  // Combined model: c -> b = [shape_weight * b_s ; b_g] = combined_modes * c.
  double shape_weight = 1;
  Eigen::MatrixXd combined_modes;
  Eigen::VectorXd combined_variances;
  // Regression fitter: [delta pose (4: scale - 1, rotation, tx, ty in the reference frame);
  // delta c] = regression * delta g, the pseudo-inverse of the texture difference's
  // estimated derivative. Empty if not trained.
  Eigen::MatrixXf regression;
  // Median and 95th percentile of the fit residual (mean |texture - model|, normalised units)
  // of the training faces at their true shapes: the yardstick of the loss rule.
  double residual_median = 0, residual_p95 = 0;

  int num_pixels() const { return static_cast<int>(pixel_index.size()); }
};

class AamModel {
 public:
  // `images` BGR or grey 8-bit, `shapes` their landmarks (0-based). `boxes` the detector's
  // relation measured on the same images. Throws Error(kData) for too few or bad shapes,
  // Error(kUsage) for bad options.
  static AamModel Train(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                        const LandmarkScheme& scheme, const FaceBoxRelation& box_relation,
                        const AamTrainingOptions& options = AamTrainingOptions());

  const std::string& scheme_name() const { return shape_.scheme_name(); }
  const ShapeModel& shape_model() const { return shape_; }
  const std::vector<AamLevel>& levels() const { return levels_; }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  const FaceBoxRelation& box_relation() const { return box_relation_; }
  double reference_size() const { return reference_size_; }
  int num_training_images() const { return num_training_images_; }
  bool has_regression() const { return !levels_.empty() && levels_[0].regression.size() > 0; }
  const std::string& features() const { return features_; }
  int num_channels() const { return features_ == "igo" ? 2 : 1; }
  // Values of a texture at `level`: its pixels times the channels.
  int texture_length(int level) const { return levels_[static_cast<size_t>(level)].num_pixels() * num_channels(); }

  // One crop level as the texture is sampled from it: the level itself (grey) or its feature
  // channels (CV_32F, the level's size).
  using FeatureLevel = std::vector<cv::Mat>;
  FeatureLevel Features(const cv::Mat& crop_level) const;

  // The crop pyramid (backends/common/face_crop.h) of `image` (BGR or grey 8-bit) for a face
  // whose landmarks are about `estimate` (image coordinates).
  FaceCrop Crop(const cv::Mat& image, const Points& estimate) const;

  // The normalised texture (zero mean, unit variance over all its values) of crop level
  // `level` (its Features()) under `shape` (that level's crop coordinates).
  Eigen::VectorXf SampleTexture(const FeatureLevel& crop, const Points& shape, int level) const;

  // The shape (level crop coordinates) of shape-model parameters b.
  Points LevelShape(const Eigen::VectorXd& shape_parameters, int level) const;

  // File: magic "hemiface-aam-model", format version, scheme, training options (from
  // version 2 with the features; version 1 files are grey and still load), then the
  // shape model, triangles, box relation and every level. Save throws Error(kOutput); Load
  // throws Error(kModel) naming the problem (magic, version, scheme, truncation, sizes).
  void Save(const std::string& path) const;
  static AamModel Load(const std::string& path, const std::string& expected_scheme);
  void Save(std::ostream& out) const;
  static AamModel Load(std::istream& in, const std::string& expected_scheme);

 private:
  void BuildLevelLayouts();

  ShapeModel shape_;
  std::vector<Triangle> triangles_;
  FaceBoxRelation box_relation_;
  double reference_size_ = 30;
  FaceCropLayout crop_layout_;
  int num_training_images_ = 0;
  std::string features_ = "grey";
  std::vector<AamLevel> levels_;
};

}  // namespace hemiface
