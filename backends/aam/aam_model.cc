#include "backends/aam/aam_model.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "backends/common/model_file.h"
#include "framework/geometry/procrustes.h"
#include "framework/stats/descriptive.h"
#include "framework/util/binary_io.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr const char* kMagic = "hemiface-aam-model";
constexpr int32_t kFormatVersion = 2;  // 1: before the features (grey only)
constexpr int32_t kFeaturesGrey = 0, kFeaturesIgo = 1;

// Principal components of the columns of `data` (already centred): orthonormal modes
// (rows x kept) and their variances, keeping `share` of the variance (at most
// columns - 1 modes). Works through the smaller of the two Gram matrices.
void Pca(const Eigen::MatrixXd& data, double share, Eigen::MatrixXd* modes, Eigen::VectorXd* variances) {
  const double n = std::max<double>(1.0, static_cast<double>(data.cols()) - 1.0);
  Eigen::MatrixXd vectors;
  Eigen::VectorXd values;
  const bool by_samples = data.cols() < data.rows();
  {
    const Eigen::MatrixXd gram = by_samples ? Eigen::MatrixXd(data.transpose() * data / n) : Eigen::MatrixXd(data * data.transpose() / n);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(gram);
    values = eigen.eigenvalues().reverse().cwiseMax(0.0);
    vectors = eigen.eigenvectors().rowwise().reverse();
  }
  const double total = values.sum();
  Eigen::Index kept = 0;
  double cumulative = 0;
  while (kept < values.size() && cumulative < share * total && values(kept) > 1e-10 * total) {
    cumulative += values(kept);
    ++kept;
  }
  *variances = values.head(kept);
  if (by_samples) {
    // data = U S V^T: the modes are data * v / |data * v|.
    *modes = data * vectors.leftCols(kept);
    for (Eigen::Index j = 0; j < kept; ++j) modes->col(j).normalize();
  } else {
    *modes = vectors.leftCols(kept);
  }
}


}  // namespace

bool AamTrainingOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "aam: " + what;
    return false;
  };
  if (!shape.Check(error)) return false;
  if (!(texture_variance_kept > 0 && texture_variance_kept <= 1)) return fail("texture_variance_kept must be in (0, 1]");
  if (!(combined_variance_kept > 0 && combined_variance_kept <= 1)) return fail("combined_variance_kept must be in (0, 1]");
  if (!(reference_size >= 8 && reference_size <= 200)) return fail("reference_size must be in [8, 200] px");
  if (levels < 1 || levels > 4) return fail("levels must be in [1, 4], got " + std::to_string(levels));
  if (reference_size / std::pow(2.0, levels - 1) < 4) return fail("reference_size is too small for that many levels");
  if (regression_images < 0) return fail("regression_images must be >= 0");
  if (features != "grey" && features != "igo") return fail("--aam-features must be grey or igo, not '" + features + "'");
  return true;
}

void AamModel::BuildLevelLayouts() {
  crop_layout_ = FaceCropLayout(shape_.mean(), reference_size_, static_cast<int>(levels_.size()));
  for (size_t l = 0; l < levels_.size(); ++l) {
    AamLevel& level = levels_[l];
    const int li = static_cast<int>(l);
    level.scale = crop_layout_.scale(li);
    level.crop_size = crop_layout_.size(li);
    level.reference = crop_layout_.Place(shape_.mean(), li);
    level.layout = PiecewiseAffineWarp(level.reference, triangles_, level.crop_size);
    level.pixel_index.clear();
    const cv::Mat& mask = level.layout.mask();
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x)
        if (mask.at<uchar>(y, x)) level.pixel_index.push_back(y * mask.cols + x);
  }
}

Points AamModel::LevelShape(const Eigen::VectorXd& shape_parameters, int level) const {
  const AamLevel& l = levels_[static_cast<size_t>(level)];
  const Eigen::RowVector2d centre = Centroid(l.reference).transpose();
  return (shape_.Shape(shape_parameters) * l.scale).rowwise() + centre;
}

FaceCrop AamModel::Crop(const cv::Mat& image, const Points& estimate) const {
  return CropFace(image, shape_.mean(), estimate, crop_layout_);
}

AamModel::FeatureLevel AamModel::Features(const cv::Mat& crop_level) const {
  if (features_ == "grey") return {crop_level};
  cv::Mat smooth, gx, gy, magnitude;
  cv::GaussianBlur(crop_level, smooth, cv::Size(0, 0), 1.0);
  cv::Sobel(smooth, gx, CV_32F, 1, 0, 3);
  cv::Sobel(smooth, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, magnitude);
  magnitude = cv::max(magnitude, 1e-3f);  // a flat patch has no direction: (0, 0)
  return {gx / magnitude, gy / magnitude};
}

Eigen::VectorXf AamModel::SampleTexture(const FeatureLevel& crop, const Points& shape, int level) const {
  const AamLevel& l = levels_[static_cast<size_t>(level)];
  const cv::Mat& triangle_of_pixel = l.layout.triangle_of_pixel();
  const cv::Mat& barycentric = l.layout.barycentric();
  const int width = l.crop_size.width;
  const int pixels = l.num_pixels();
  Eigen::VectorXf texture(pixels * static_cast<int>(crop.size()));
  for (int j = 0; j < pixels; ++j) {
    const int index = l.pixel_index[static_cast<size_t>(j)];
    const int px = index % width, py = index / width;
    const Triangle& t = triangles_[static_cast<size_t>(triangle_of_pixel.at<int>(py, px))];
    const cv::Vec2f bc = barycentric.at<cv::Vec2f>(py, px);
    const double a = bc[0], b = bc[1], c = 1.0 - a - b;
    const double x = a * shape(t[0], 0) + b * shape(t[1], 0) + c * shape(t[2], 0);
    const double y = a * shape(t[0], 1) + b * shape(t[1], 1) + c * shape(t[2], 1);
    for (size_t c = 0; c < crop.size(); ++c) texture(static_cast<int>(c) * pixels + j) = SampleBilinear(crop[c], x, y);
  }
  const float mean = texture.mean();
  texture.array() -= mean;
  const float sd = std::sqrt(texture.squaredNorm() / static_cast<float>(texture.size()));
  if (sd > 1e-6f) {
    texture /= sd;
  } else {
    texture.setZero();
  }
  return texture;
}

AamModel AamModel::Train(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes, const LandmarkScheme& scheme,
                         const FaceBoxRelation& box_relation, const AamTrainingOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (images.size() != shapes.size()) throw Error(ErrorKind::kData, "aam: images and shapes differ in number");
  for (size_t i = 0; i < images.size(); ++i)
    if (images[i].empty() || images[i].depth() != CV_8U)
      throw Error(ErrorKind::kData, "aam: training image " + std::to_string(i) + " is empty or not 8-bit");
  AamModel model;
  model.shape_ = ShapeModel::Train(shapes, scheme, options.shape);
  model.triangles_ = DelaunayTriangles(model.shape_.mean());
  model.box_relation_ = box_relation;
  model.reference_size_ = options.reference_size;
  model.num_training_images_ = static_cast<int>(images.size());
  model.features_ = options.features;
  model.levels_.resize(static_cast<size_t>(options.levels));
  model.BuildLevelLayouts();

  const int n = static_cast<int>(images.size());
  std::vector<FaceCrop> crops;
  std::vector<std::vector<FeatureLevel>> features(static_cast<size_t>(n));  // per image, per level
  std::vector<Eigen::VectorXd> shape_parameters;
  for (int i = 0; i < n; ++i) {
    crops.push_back(model.Crop(images[static_cast<size_t>(i)], shapes[static_cast<size_t>(i)]));
    for (const cv::Mat& level : crops.back().levels) features[static_cast<size_t>(i)].push_back(model.Features(level));
    Eigen::VectorXd b;
    model.shape_.Constrain(shapes[static_cast<size_t>(i)], &b);
    shape_parameters.push_back(b);
  }
  const int shape_modes = model.shape_.num_modes();
  std::mt19937_64 random(options.seed);

  for (int l = 0; l < options.levels; ++l) {
    AamLevel& level = model.levels_[static_cast<size_t>(l)];
    const double factor = std::pow(0.5, l);
    const int pixels = model.texture_length(l);
    std::vector<Points> true_shapes;
    Eigen::MatrixXd textures(pixels, n);
    for (int i = 0; i < n; ++i) {
      true_shapes.push_back(crops[static_cast<size_t>(i)].ToCrop(shapes[static_cast<size_t>(i)]) * factor);
      textures.col(i) = model.SampleTexture(features[static_cast<size_t>(i)][static_cast<size_t>(l)], true_shapes.back(), l).cast<double>();
    }
    const Eigen::VectorXd texture_mean = textures.rowwise().mean();
    textures.colwise() -= texture_mean;
    Eigen::MatrixXd texture_modes;
    Eigen::VectorXd texture_variances;
    Pca(textures, options.texture_variance_kept, &texture_modes, &texture_variances);
    level.texture_mean = texture_mean.cast<float>();
    level.texture_modes = texture_modes.cast<float>();
    level.texture_variances = texture_variances.cast<float>();
    const Eigen::MatrixXd texture_parameters = texture_modes.transpose() * textures;  // modes x n

    std::vector<double> residuals;
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd r = textures.col(i) - texture_modes * texture_parameters.col(i);
      residuals.push_back(r.cwiseAbs().mean());
    }
    std::sort(residuals.begin(), residuals.end());
    level.residual_median = Percentile(residuals, 0.5);
    level.residual_p95 = Percentile(residuals, 0.95);

    // Combined model: shape parameters weighted so a unit of either has the same energy.
    const double shape_total = model.shape_.variances().sum();
    level.shape_weight = shape_total > 0 ? std::sqrt(texture_variances.sum() / shape_total) : 1.0;
    const int texture_modes_count = static_cast<int>(texture_modes.cols());
    Eigen::MatrixXd combined(shape_modes + texture_modes_count, n);
    for (int i = 0; i < n; ++i) {
      combined.col(i).head(shape_modes) = level.shape_weight * shape_parameters[static_cast<size_t>(i)];
      combined.col(i).tail(texture_modes_count) = texture_parameters.col(i);
    }
    Eigen::MatrixXd combined_modes;
    Eigen::VectorXd combined_variances;
    Pca(combined, options.combined_variance_kept, &combined_modes, &combined_variances);
    level.combined_modes = combined_modes;
    level.combined_variances = combined_variances;

    if (options.regression_images == 0) continue;
    // Regression fitter (Cootes & Taylor, "Statistical models of appearance", 7.4): the
    // derivative of the texture difference with respect to each pose and combined parameter,
    // estimated by displacing that one parameter of training faces by known amounts, averaged;
    // the update is its pseudo-inverse: a (4 + q) x (4 + q) solve however many pixels and
    // faces, where regressing on random joint perturbations needs thousands of samples.
    const int q = static_cast<int>(combined_modes.cols());
    std::vector<int> order(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
    std::shuffle(order.begin(), order.end(), random);
    const int images_used = std::min(n, options.regression_images);
    Eigen::VectorXd range(4 + q);
    range.head<4>() << 0.05, 0.05, 0.05 * level.scale, 0.05 * level.scale;  // scale, rotation (rad), x and y (px)
    for (int j = 0; j < q; ++j) range(4 + j) = 0.5 * std::sqrt(combined_variances(j));
    const Eigen::RowVector2d centre = Centroid(level.reference).transpose();
    Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(pixels, 4 + q);
    for (int k = 0; k < images_used; ++k) {
      const int i = order[static_cast<size_t>(k)];
      const FeatureLevel& crop = features[static_cast<size_t>(i)][static_cast<size_t>(l)];
      const Eigen::VectorXd c = combined_modes.transpose() * combined.col(i);
      const Points true_model_shape = model.LevelShape(combined_modes.topRows(shape_modes) * c / level.shape_weight, l);
      // The true pose: the model shape of the true parameters onto the true shape.
      const ProcrustesResult pose = AlignProcrustes(true_model_shape, true_shapes[static_cast<size_t>(i)], {}, SimilarityOptions());
      for (int j = 0; j < 4 + q; ++j) {
        for (double fraction : {-1.0, -0.5, 0.5, 1.0}) {
          Eigen::VectorXd delta = Eigen::VectorXd::Zero(4 + q);
          delta(j) = fraction * range(j);
          const Eigen::VectorXd perturbed = c + delta.tail(q);
          const Points model_shape =
              j < 4 ? true_model_shape : model.LevelShape(combined_modes.topRows(shape_modes) * perturbed / level.shape_weight, l);
          // Pose perturbation in the reference frame about its centre, then the true pose.
          const Eigen::Matrix2d m = (Eigen::Matrix2d() << 1 + delta(0), -delta(1), delta(1), 1 + delta(0)).finished();
          const Points moved =
              ((model_shape.rowwise() - centre) * m.transpose()).rowwise() + (centre + Eigen::RowVector2d(delta(2), delta(3)));
          const Points in_crop = ((moved * pose.rotation.transpose()) * pose.scale).rowwise() + pose.translation.transpose();
          const Eigen::VectorXd model_texture =
              texture_mean + texture_modes * (combined_modes.bottomRows(texture_modes_count) * perturbed);
          const Eigen::VectorXd difference = model.SampleTexture(crop, in_crop, l).cast<double>() - model_texture;
          jacobian.col(j) += difference / (delta(j) * 4.0 * images_used);
        }
      }
    }
    // A Gaussian prior on the combined parameters (their training variances against the
    // texture residual's variance per pixel) keeps modes the texture barely sees from taking
    // huge steps, as the shape prior does for the project-out fitter.
    Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const double noise = std::pow(1.25 * level.residual_median, 2);
    for (int j = 0; j < q; ++j) normal(4 + j, 4 + j) += noise / combined_variances(j);
    normal.diagonal().array() += 1e-6 * normal.trace() / static_cast<double>(normal.rows());
    const Eigen::MatrixXd regression = normal.ldlt().solve(jacobian.transpose());
    level.regression = regression.cast<float>();
  }
  return model;
}

void AamModel::Save(const std::string& path) const {
  std::ofstream out = OpenModelForWriting(path, "AAM model");
  Save(out);
}

AamModel AamModel::Load(const std::string& path, const std::string& expected_scheme) {
  std::ifstream in = OpenModelForReading(path, "AAM model");
  return Load(in, expected_scheme);
}

void AamModel::Save(std::ostream& out) const {
  BinaryWriter writer(out, "AAM model");
  writer.Header(kMagic, kFormatVersion, scheme_name());
  writer.Value<double>(reference_size_);
  writer.Value<int32_t>(static_cast<int32_t>(levels_.size()));
  writer.Value<int32_t>(num_training_images_);
  writer.Value<int32_t>(features_ == "igo" ? kFeaturesIgo : kFeaturesGrey);
  shape_.Save(out);
  writer.Value<int32_t>(static_cast<int32_t>(triangles_.size()));
  for (const Triangle& t : triangles_)
    for (int v : t) writer.Value<int32_t>(v);
  WriteBoxRelation(&writer, box_relation_);
  for (const AamLevel& level : levels_) {
    writer.Matrix(level.texture_mean);
    writer.Matrix(level.texture_modes);
    writer.Matrix(level.texture_variances);
    writer.Value<double>(level.shape_weight);
    writer.Matrix(level.combined_modes);
    writer.Matrix(level.combined_variances);
    writer.Matrix(level.regression);
    writer.Value<double>(level.residual_median);
    writer.Value<double>(level.residual_p95);
  }
  writer.Finish();
}

AamModel AamModel::Load(std::istream& in, const std::string& expected_scheme) {
  BinaryReader reader(in, "AAM model");
  const int32_t version = reader.Header(kMagic, 1, kFormatVersion, expected_scheme);
  AamModel model;
  model.reference_size_ = reader.Value<double>("reference size");
  const int32_t levels = reader.Value<int32_t>("level count");
  model.num_training_images_ = reader.Value<int32_t>("training image count");
  if (version >= 2) {
    const int32_t features = reader.Value<int32_t>("features");
    if (features != kFeaturesGrey && features != kFeaturesIgo) reader.Fail("unknown features " + std::to_string(features));
    model.features_ = features == kFeaturesIgo ? "igo" : "grey";
  }
  if (!(model.reference_size_ >= 8 && model.reference_size_ <= 200) || levels < 1 || levels > 4)
    reader.Fail("bad reference size or level count");
  model.shape_ = ShapeModel::Load(in, expected_scheme);
  const int32_t triangles = reader.Value<int32_t>("triangle count");
  if (triangles < 1 || triangles > 4 * model.shape_.num_points()) reader.Fail("bad triangle count");
  for (int32_t t = 0; t < triangles; ++t) {
    Triangle tri;
    for (int& v : tri) {
      v = reader.Value<int32_t>("triangles");
      if (v < 0 || v >= model.shape_.num_points()) reader.Fail("triangle vertex out of range");
    }
    model.triangles_.push_back(tri);
  }
  model.box_relation_ = ReadBoxRelation(&reader);
  CheckCropLayout(reader, FaceCropLayout(model.shape_.mean(), model.reference_size_, levels));
  model.levels_.resize(static_cast<size_t>(levels));
  model.BuildLevelLayouts();
  const int shape_modes = model.shape_.num_modes();
  for (size_t l = 0; l < model.levels_.size(); ++l) {
    AamLevel& level = model.levels_[l];
    const int pixels = model.texture_length(static_cast<int>(l));
    level.texture_mean = reader.Matrix<float>("texture mean", pixels, 1);
    level.texture_modes = reader.Matrix<float>("texture modes", pixels);
    const int64_t k = level.texture_modes.cols();
    level.texture_variances = reader.Matrix<float>("texture variances", k, 1);
    level.shape_weight = reader.Value<double>("shape weight");
    level.combined_modes = reader.Matrix<double>("combined modes", shape_modes + k);
    const int64_t q = level.combined_modes.cols();
    level.combined_variances = reader.Matrix<double>("combined variances", q, 1);
    const Eigen::MatrixXf regression = reader.Matrix<float>("regression");
    if (regression.size() > 0 && (regression.rows() != 4 + q || regression.cols() != pixels))
      reader.Fail("bad size of regression");
    level.regression = regression;
    level.residual_median = reader.Value<double>("residual statistics");
    level.residual_p95 = reader.Value<double>("residual statistics");
    if (!(level.shape_weight > 0)) reader.Fail("bad shape weight");
  }
  return model;
}

}  // namespace hemiface
