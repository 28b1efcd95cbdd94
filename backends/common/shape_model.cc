#include "backends/common/shape_model.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <istream>
#include <ostream>

#include "framework/util/binary_io.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr const char* kMagic = "hemiface-shape-model";
constexpr int32_t kFormatVersion = 1;

// Centred, unit RMS size.
Points Normalised(const Points& p) { return Centred(p) / RmsSize(p); }

}  // namespace

Eigen::VectorXd ToVector(const Points& p) {
  Eigen::VectorXd v(2 * p.rows());
  for (Eigen::Index i = 0; i < p.rows(); ++i) v.segment<2>(2 * i) = p.row(i).transpose();
  return v;
}

Points FromVector(const Eigen::VectorXd& v) {
  Points p(v.size() / 2, 2);
  for (Eigen::Index i = 0; i < p.rows(); ++i) p.row(i) = v.segment<2>(2 * i).transpose();
  return p;
}

GeneralisedProcrustesResult GeneralisedProcrustes(const std::vector<Points>& shapes, int max_iterations, double tolerance) {
  GeneralisedProcrustesResult result;
  result.mean = Normalised(shapes.front());
  const Points orientation = result.mean;
  for (int iteration = 1; iteration <= max_iterations; ++iteration) {
    Points sum = Points::Zero(result.mean.rows(), 2);
    for (const Points& s : shapes) sum += AlignProcrustes(s, result.mean, {}, SimilarityOptions()).aligned;
    // Re-normalise the new mean and keep it oriented like the first shape, so the
    // alignment cannot drift in scale or rotation.
    Points mean = AlignProcrustes(Normalised(sum), orientation, {}, ProcrustesOptions()).aligned;
    mean = Normalised(mean);
    const double change = std::sqrt((mean - result.mean).rowwise().squaredNorm().mean());
    result.mean = mean;
    result.iterations = iteration;
    if (change < tolerance) {
      result.converged = true;
      break;
    }
  }
  // Turn the mean to the training faces' average orientation in their images (the circular
  // mean of the angles that carry the mean onto each shape), so that "upright" in the model
  // frame means upright in an image, not "like the first shape".
  double sin_sum = 0, cos_sum = 0;
  for (const Points& s : shapes) {
    const Eigen::Matrix2d r = AlignProcrustes(result.mean, s, {}, SimilarityOptions()).rotation;
    sin_sum += r(1, 0);
    cos_sum += r(0, 0);
  }
  const double angle = std::atan2(sin_sum, cos_sum);
  const Eigen::Matrix2d turn = (Eigen::Matrix2d() << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle)).finished();
  result.mean = result.mean * turn.transpose();
  for (const Points& s : shapes) result.aligned.push_back(AlignProcrustes(s, result.mean, {}, SimilarityOptions()).aligned);
  return result;
}

bool ShapeModelOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "shape model: " + what;
    return false;
  };
  if (!(variance_kept > 0 && variance_kept <= 1)) return fail("variance_kept must be in (0, 1]");
  if (!(limit_sd > 0 && std::isfinite(limit_sd))) return fail("limit_sd must be > 0");
  if (max_modes < 0) return fail("max_modes must be >= 0");
  return true;
}

ShapeModel ShapeModel::Train(const std::vector<Points>& shapes, const LandmarkScheme& scheme, const ShapeModelOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (shapes.size() < 2) throw Error(ErrorKind::kData, "shape model: need at least 2 training shapes, got " + std::to_string(shapes.size()));
  for (size_t i = 0; i < shapes.size(); ++i) {
    if (shapes[i].rows() != scheme.num_points)
      throw Error(ErrorKind::kData, "shape model: training shape " + std::to_string(i) + " has " +
                                        std::to_string(shapes[i].rows()) + " points; scheme '" + scheme.name + "' has " +
                                        std::to_string(scheme.num_points));
    if (!shapes[i].allFinite() || RmsSize(shapes[i]) <= 0)
      throw Error(ErrorKind::kData, "shape model: training shape " + std::to_string(i) + " is degenerate or not finite");
  }
  const GeneralisedProcrustesResult gpa = GeneralisedProcrustes(shapes);
  ShapeModel model;
  model.scheme_name_ = scheme.name;
  model.mean_ = gpa.mean;
  model.limit_sd_ = options.limit_sd;

  const Eigen::VectorXd mean = ToVector(gpa.mean);
  Eigen::MatrixXd deviations(mean.size(), static_cast<Eigen::Index>(shapes.size()));
  // Project the aligned shapes into the tangent space at the mean (Cootes & Taylor): scaling
  // each by (m.m)/(x.m) removes the size change that aligning to a unit mean adds, which
  // would otherwise show up as a spurious extra mode.
  for (size_t i = 0; i < gpa.aligned.size(); ++i) {
    const Eigen::VectorXd x = ToVector(gpa.aligned[i]);
    deviations.col(static_cast<Eigen::Index>(i)) = x * (mean.squaredNorm() / x.dot(mean)) - mean;
  }
  const Eigen::MatrixXd covariance = deviations * deviations.transpose() / static_cast<double>(shapes.size() - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const Eigen::VectorXd values = eigen.eigenvalues().reverse().cwiseMax(0.0);
  const double total = values.sum();
  Eigen::Index kept = 0;
  double cumulative = 0;
  while (kept < values.size() && (total <= 0 || cumulative < options.variance_kept * total) &&
         (options.max_modes == 0 || kept < options.max_modes) && values(kept) > 1e-12 * std::max(total, 1e-300)) {
    cumulative += values(kept);
    ++kept;
  }
  model.variances_ = values.head(kept);
  model.modes_ = eigen.eigenvectors().rowwise().reverse().leftCols(kept);
  model.variance_kept_ = total > 0 ? cumulative / total : 1.0;
  return model;
}

Eigen::VectorXd ShapeModel::Parameters(const Points& aligned) const { return modes_.transpose() * (ToVector(aligned) - ToVector(mean_)); }

Points ShapeModel::Shape(const Eigen::VectorXd& parameters) const { return FromVector(ToVector(mean_) + modes_ * parameters); }

Eigen::VectorXd ShapeModel::Clamp(const Eigen::VectorXd& parameters) const {
  const Eigen::ArrayXd limit = limit_sd_ * variances_.array().sqrt();
  return parameters.array().max(-limit).min(limit).matrix();
}

Points ShapeModel::Constrain(const Points& image_shape, Eigen::VectorXd* parameters, ProcrustesResult* model_to_image) const {
  // Alternate (Cootes & Taylor): the pose that maps the current model shape onto the image
  // shape, then the parameters of the image shape brought into the model frame (tangent
  // space), clamped. Converges in a few rounds.
  constexpr int kMaxRounds = 20;
  const Eigen::VectorXd mean = ToVector(mean_);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(modes_.cols());
  ProcrustesResult pose;
  for (int round = 0; round < kMaxRounds; ++round) {
    pose = AlignProcrustes(Shape(b), image_shape, {}, SimilarityOptions());
    // Invert image = s R model + t, row by row: model = (image - t) R / s.
    const Points in_model = ((image_shape.rowwise() - pose.translation.transpose()) * pose.rotation) / pose.scale;
    const Eigen::VectorXd x = ToVector(in_model);
    const Eigen::VectorXd next = Clamp(modes_.transpose() * (x * (mean.squaredNorm() / x.dot(mean)) - mean));
    const double change = (next - b).norm();
    b = next;
    if (change < 1e-12) break;
  }
  pose = AlignProcrustes(Shape(b), image_shape, {}, SimilarityOptions());
  if (parameters) *parameters = b;
  if (model_to_image) *model_to_image = pose;
  return pose.aligned;
}

void ShapeModel::Save(std::ostream& out) const {
  BinaryWriter writer(out, "shape model");
  writer.Header(kMagic, kFormatVersion, scheme_name_);
  writer.Value<int32_t>(static_cast<int32_t>(mean_.rows()));
  writer.Value<int32_t>(static_cast<int32_t>(modes_.cols()));
  writer.Value<double>(variance_kept_);
  writer.Value<double>(limit_sd_);
  const Eigen::VectorXd mean = ToVector(mean_);
  out.write(reinterpret_cast<const char*>(mean.data()), static_cast<std::streamsize>(mean.size() * sizeof(double)));
  out.write(reinterpret_cast<const char*>(modes_.data()), static_cast<std::streamsize>(modes_.size() * sizeof(double)));
  out.write(reinterpret_cast<const char*>(variances_.data()), static_cast<std::streamsize>(variances_.size() * sizeof(double)));
  writer.Finish();
}

ShapeModel ShapeModel::Load(std::istream& in, const std::string& expected_scheme) {
  BinaryReader reader(in, "shape model");
  reader.Header(kMagic, kFormatVersion, expected_scheme);
  ShapeModel model;
  model.scheme_name_ = expected_scheme;
  const int32_t points = reader.Value<int32_t>("point count");
  const int32_t modes = reader.Value<int32_t>("mode count");
  if (points < 1 || points > 100000 || modes < 0 || modes > 2 * points) reader.Fail("bad sizes");
  model.variance_kept_ = reader.Value<double>("variance kept");
  model.limit_sd_ = reader.Value<double>("limit");
  reader.Require(sizeof(double) * (2 * static_cast<uint64_t>(points) * (1 + static_cast<uint64_t>(modes)) + modes), "values");
  Eigen::VectorXd mean(2 * points);
  reader.Finite(mean.data(), mean.size(), "mean");
  model.mean_ = FromVector(mean);
  // The model frame's mean is centred with unit RMS size (Train normalises it); the crop
  // layouts of the trackers are sized from it.
  if (!(Centroid(model.mean_).norm() < 1e-6 && std::abs(RmsSize(model.mean_) - 1) < 1e-6))
    reader.Fail("mean shape is not centred with unit RMS size");
  model.modes_.resize(2 * points, modes);
  reader.Finite(model.modes_.data(), model.modes_.size(), "modes");
  model.variances_.resize(modes);
  reader.Finite(model.variances_.data(), model.variances_.size(), "variances");
  return model;
}

}  // namespace hemiface
