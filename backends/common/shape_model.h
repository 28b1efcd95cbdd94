#pragma once
// Statistical shape model (Cootes & Taylor point distribution model), shared by the AAM and
// ASM backends: generalised Procrustes alignment of training shapes, PCA keeping a chosen
// share of the variance, and parameters limited to +-k standard deviations.

#include <Eigen/Core>
#include <iosfwd>
#include <string>
#include <vector>

#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"
#include "framework/geometry/procrustes.h"

namespace hemiface {

// Shapes as vectors (x0, y0, x1, y1, ...) for PCA and model bases; Points (N x 2) everywhere else.
Eigen::VectorXd ToVector(const Points& points);
Points FromVector(const Eigen::VectorXd& vector);

struct GeneralisedProcrustesResult {
  Points mean;                  // centred, unit RMS size, upright: the shapes' average orientation
  std::vector<Points> aligned;  // every input shape similarity-aligned onto the mean
  int iterations = 0;
  bool converged = false;
};

// Aligns every shape to the evolving mean by similarity transforms (translation, scale,
// proper rotation), re-estimating and re-normalising the mean, until the mean moves less
// than `tolerance` (RMS per point) or `max_iterations`. requires: >= 1 shape, all of the
// same point count, none degenerate (all points equal).
GeneralisedProcrustesResult GeneralisedProcrustes(const std::vector<Points>& shapes, int max_iterations = 50,
                                                  double tolerance = 1e-10);

struct ShapeModelOptions {
  double variance_kept = 0.98;  // share of the aligned shapes' variance the modes keep, (0, 1]
  double limit_sd = 3.0;        // parameters are clamped to +-limit_sd standard deviations
  int max_modes = 0;            // 0: as many as variance_kept needs

  bool Check(std::string* error) const;
};

class ShapeModel {
 public:
  // Trains on `shapes` (image coordinates, any pose). Throws Error(kData) for fewer than 2
  // shapes, a shape whose point count is not the scheme's, or non-finite coordinates;
  // Error(kUsage) if options fail Check.
  static ShapeModel Train(const std::vector<Points>& shapes, const LandmarkScheme& scheme,
                          const ShapeModelOptions& options = ShapeModelOptions());

  const std::string& scheme_name() const { return scheme_name_; }
  int num_points() const { return static_cast<int>(mean_.rows()); }
  int num_modes() const { return static_cast<int>(modes_.cols()); }
  const Points& mean() const { return mean_; }                  // centred, unit RMS size
  const Eigen::MatrixXd& modes() const { return modes_; }       // (2N x modes), orthonormal columns
  const Eigen::VectorXd& variances() const { return variances_; }  // per mode, descending
  double variance_kept() const { return variance_kept_; }       // share actually kept
  double limit_sd() const { return limit_sd_; }

  // Shape parameters of a shape already in the model frame (aligned to the mean).
  Eigen::VectorXd Parameters(const Points& aligned) const;
  // The model frame shape of parameters b: mean + modes * b.
  Points Shape(const Eigen::VectorXd& parameters) const;
  // Each parameter limited to +-limit_sd * sqrt(variance).
  Eigen::VectorXd Clamp(const Eigen::VectorXd& parameters) const;

  // The nearest plausible shape to an image shape: align it to the mean (similarity),
  // take its parameters, clamp them, rebuild and map back to the image. Optionally returns
  // the clamped parameters and the transform (image = scale * R * model + t).
  Points Constrain(const Points& image_shape, Eigen::VectorXd* parameters = nullptr,
                   ProcrustesResult* model_to_image = nullptr) const;

  // Binary file: magic "hemiface-shape-model", format version, scheme name, sizes, values.
  // Save throws Error(kOutput); Load throws Error(kModel) naming what is wrong (magic,
  // version, scheme, sizes beyond the data left, a mean not centred with unit RMS size).
  void Save(std::ostream& out) const;
  static ShapeModel Load(std::istream& in, const std::string& expected_scheme);

 private:
  std::string scheme_name_;
  Points mean_;
  Eigen::MatrixXd modes_;
  Eigen::VectorXd variances_;
  double variance_kept_ = 0;
  double limit_sd_ = 3.0;
};

}  // namespace hemiface
