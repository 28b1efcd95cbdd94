#include "backends/asm/asm_model.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "backends/common/model_file.h"
#include "framework/stats/descriptive.h"
#include "framework/util/binary_io.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr const char* kMagic = "hemiface-asm-model";
constexpr int32_t kFormatVersion = 2;  // 1: before the search kind (profiles only)
constexpr int32_t kSearchProfiles = 0, kSearchRegression = 1;
// The crop reaches one unit RMS size beyond the mean shape, so that profiles searched from
// the coarsest level's jaw still sample image rather than replicated border.
constexpr double kCropMargin = 1.0;

// Divides a derivative profile by the sum of its absolute values (zero stays zero).
void NormaliseProfile(float* profile, int length) {
  float sum = 0;
  for (int j = 0; j < length; ++j) sum += std::abs(profile[j]);
  if (sum < 1e-6f) {
    std::fill(profile, profile + length, 0.0f);
    return;
  }
  for (int j = 0; j < length; ++j) profile[j] /= sum;
}

}  // namespace

std::vector<ContourNeighbours> IBug68ContourNeighbours() {
  std::vector<ContourNeighbours> n(68);
  auto open = [&](int first, int last) {
    for (int i = first; i <= last; ++i) n[static_cast<size_t>(i)] = {std::max(first, i - 1), std::min(last, i + 1)};
  };
  auto closed = [&](int first, int last) {
    for (int i = first; i <= last; ++i)
      n[static_cast<size_t>(i)] = {i == first ? last : i - 1, i == last ? first : i + 1};
  };
  open(0, 16);
  open(17, 21);
  open(22, 26);
  open(27, 30);
  open(31, 35);
  closed(36, 41);
  closed(42, 47);
  closed(48, 59);
  closed(60, 67);
  n[30] = {32, 34};  // the nose tip searches along the nose
  return n;
}

bool AsmTrainingOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "asm: " + what;
    return false;
  };
  if (!shape.Check(error)) return false;
  if (!(reference_size >= 8 && reference_size <= 200)) return fail("reference_size must be in [8, 200] px");
  if (levels < 1 || levels > 4) return fail("levels must be in [1, 4], got " + std::to_string(levels));
  if (reference_size / std::pow(2.0, levels - 1) < 4) return fail("reference_size is too small for that many levels");
  if (profile_half_length < 1 || profile_half_length > 12)
    return fail("profile_half_length must be in [1, 12], got " + std::to_string(profile_half_length));
  if (fitter != "profiles" && fitter != "regression") return fail("--asm-fitter must be profiles or regression, not '" + fitter + "'");
  return fitter != "regression" || regression.Check(error);
}

FaceCrop AsmModel::Crop(const cv::Mat& image, const Points& estimate) const {
  return CropFace(image, shape_.mean(), estimate, crop_layout_);
}

Eigen::Matrix<double, Eigen::Dynamic, 2> AsmModel::Normals(const Points& shape) const {
  Eigen::Matrix<double, Eigen::Dynamic, 2> normals(shape.rows(), 2);
  for (Eigen::Index i = 0; i < shape.rows(); ++i) {
    const ContourNeighbours& n = neighbours_[static_cast<size_t>(i)];
    const Eigen::RowVector2d tangent = shape.row(n.next) - shape.row(n.previous);
    const double length = tangent.norm();
    if (length < 1e-9) {
      normals.row(i) << 1, 0;
    } else {
      normals.row(i) << -tangent.y() / length, tangent.x() / length;
    }
  }
  return normals;
}

void AsmModel::SampleProfile(const cv::Mat& level, const Eigen::RowVector2d& point, const Eigen::RowVector2d& normal,
                             int length, float* out) {
  assert(length >= 1 && length <= 129);
  const int half = length / 2;
  // Samples at t = -(half + 1) .. half + 1; value j is sample[j + 2] - sample[j].
  float samples[2 * 64 + 3];
  const int count = length + 2;
  for (int s = 0; s < count; ++s) {
    const double t = s - (half + 1);
    samples[s] = SampleBilinear(level, point.x() + t * normal.x(), point.y() + t * normal.y());
  }
  for (int j = 0; j < length; ++j) out[j] = samples[j + 2] - samples[j];
}

double AsmModel::Distance(int level, int point, const float* profile) const {
  const AsmLevel& l = levels_[static_cast<size_t>(level)];
  const int d = profile_length();
  // Called for every candidate offset of every landmark: vectors of at most 25 values
  // (profile_half_length <= 12) on the stack, not the heap.
  using Profile = Eigen::Matrix<float, Eigen::Dynamic, 1, 0, 25, 1>;
  Profile g = Eigen::Map<const Eigen::VectorXf>(profile, d);
  NormaliseProfile(g.data(), d);
  g -= l.profile_mean.col(point);
  const Profile sg = l.profile_inverse_covariance.middleCols(static_cast<Eigen::Index>(point) * d, d) * g;
  return static_cast<double>(g.dot(sg));
}

double AsmModel::MeanDistance(const cv::Mat& level_image, int level, const Points& shape) const {
  const Eigen::Matrix<double, Eigen::Dynamic, 2> normals = Normals(shape);
  const int d = profile_length();
  float profile[129];
  double sum = 0;
  for (Eigen::Index i = 0; i < shape.rows(); ++i) {
    SampleProfile(level_image, shape.row(i), normals.row(i), d, profile);
    sum += Distance(level, static_cast<int>(i), profile);
  }
  return sum / static_cast<double>(shape.rows());
}

double AsmModel::ImageDistance(const cv::Mat& image, const Points& shape) const {
  if (!shape.allFinite()) return std::numeric_limits<double>::infinity();
  const FaceCrop crop = Crop(image, shape);
  return MeanDistance(crop.levels[0], 0, crop.ToCrop(shape));
}

AsmModel AsmModel::Train(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes, const LandmarkScheme& scheme,
                         const FaceBoxRelation& box_relation, const AsmTrainingOptions& options,
                         const std::vector<std::optional<FaceBox>>& detections,
                         const std::function<void(const std::string&)>& progress) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (images.size() != shapes.size()) throw Error(ErrorKind::kData, "asm: images and shapes differ in number");
  if (scheme.name != "ibug68")
    throw Error(ErrorKind::kData, "asm: no contour table for scheme '" + scheme.name + "' (only ibug68 has one)");
  for (size_t i = 0; i < images.size(); ++i)
    if (images[i].empty() || images[i].depth() != CV_8U)
      throw Error(ErrorKind::kData, "asm: training image " + std::to_string(i) + " is empty or not 8-bit");
  AsmModel model;
  model.shape_ = ShapeModel::Train(shapes, scheme, options.shape);
  model.neighbours_ = IBug68ContourNeighbours();
  model.box_relation_ = box_relation;
  model.profile_half_length_ = options.profile_half_length;
  model.num_training_images_ = static_cast<int>(images.size());
  model.crop_layout_ = FaceCropLayout(model.shape_.mean(), options.reference_size, options.levels, kCropMargin);
  model.levels_.resize(static_cast<size_t>(options.levels));

  const int n = static_cast<int>(images.size());
  const int points = model.shape_.num_points();
  const int d = model.profile_length();
  // profiles[l](:, i * n + k): landmark i of image k at level l, normalised.
  std::vector<Eigen::MatrixXf> profiles(static_cast<size_t>(options.levels), Eigen::MatrixXf(d, points * n));
  for (int k = 0; k < n; ++k) {
    const FaceCrop crop = model.Crop(images[static_cast<size_t>(k)], shapes[static_cast<size_t>(k)]);
    const Points in_crop = crop.ToCrop(shapes[static_cast<size_t>(k)]);
    for (int l = 0; l < options.levels; ++l) {
      const Points shape = in_crop * std::pow(0.5, l);
      const Eigen::Matrix<double, Eigen::Dynamic, 2> normals = model.Normals(shape);
      for (int i = 0; i < points; ++i) {
        float* g = profiles[static_cast<size_t>(l)].col(i * n + k).data();
        SampleProfile(crop.levels[static_cast<size_t>(l)], shape.row(i), normals.row(i), d, g);
        NormaliseProfile(g, d);
      }
    }
  }
  // Shrinkage towards the average variance (see the header): invertible with any n.
  const double shrink = static_cast<double>(d) / (d + n);
  for (int l = 0; l < options.levels; ++l) {
    AsmLevel& level = model.levels_[static_cast<size_t>(l)];
    level.profile_mean.resize(d, points);
    level.profile_inverse_covariance.resize(d, static_cast<Eigen::Index>(d) * points);
    for (int i = 0; i < points; ++i) {
      const Eigen::MatrixXd samples = profiles[static_cast<size_t>(l)].middleCols(static_cast<Eigen::Index>(i) * n, n).cast<double>();
      const Eigen::VectorXd mean = samples.rowwise().mean();
      const Eigen::MatrixXd centred = samples.colwise() - mean;
      const Eigen::MatrixXd covariance = centred * centred.transpose() / std::max(1, n - 1);
      const double average = std::max(covariance.trace() / d, 1e-8);
      const Eigen::MatrixXd shrunk =
          (1 - shrink) * covariance + shrink * average * Eigen::MatrixXd::Identity(d, d);
      level.profile_mean.col(i) = mean.cast<float>();
      level.profile_inverse_covariance.middleCols(static_cast<Eigen::Index>(i) * d, d) =
          shrunk.ldlt().solve(Eigen::MatrixXd::Identity(d, d)).cast<float>();
    }
    std::vector<double> distances;
    for (int k = 0; k < n; ++k) {
      double sum = 0;
      for (int i = 0; i < points; ++i) sum += model.Distance(l, i, profiles[static_cast<size_t>(l)].col(i * n + k).data());
      distances.push_back(sum / points);
    }
    std::sort(distances.begin(), distances.end());
    level.distance_median = Percentile(distances, 0.5);
    level.distance_p95 = Percentile(distances, 0.95);
  }
  if (options.fitter == "regression") {
    if (!detections.empty() && detections.size() != images.size())
      throw Error(ErrorKind::kData, "asm: images and detections differ in number");
    const std::vector<std::optional<FaceBox>> boxes = detections.empty() ? std::vector<std::optional<FaceBox>>(images.size()) : detections;
    model.regression_fit_distance_p95_ = model.RegressionFitDistance(images, shapes, boxes, options.regression, progress);
    model.regression_ = RegressionSearch::Train(images, shapes, boxes, box_relation, model.shape_.mean(), options.regression, progress);
  }
  return model;
}

double AsmModel::RegressionFitDistance(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                                       const std::vector<std::optional<FaceBox>>& boxes, const RegressionSearchOptions& options,
                                       const std::function<void(const std::string&)>& progress) const {
  // See distance_reference(). With fewer than 5 images every image is both trained on and fitted.
  std::vector<cv::Mat> train_images;
  std::vector<Points> train_shapes;
  std::vector<std::optional<FaceBox>> train_boxes;
  std::vector<size_t> held_out;
  for (size_t i = 0; i < images.size(); ++i) {
    if (i % 5 == 4) held_out.push_back(i);
    if (i % 5 != 4 || images.size() < 5) {
      train_images.push_back(images[i]);
      train_shapes.push_back(shapes[i]);
      train_boxes.push_back(boxes[i]);
    }
  }
  if (progress) progress("the fits' profile distance: a cascade on " + std::to_string(train_images.size()) + " of the " +
                         std::to_string(images.size()) + " images fits the other " + std::to_string(held_out.size()));
  const RegressionSearch search = RegressionSearch::Train(train_images, train_shapes, train_boxes, box_relation_, shape_.mean(), options);
  std::vector<double> distances;
  std::mt19937 rng(options.seed + 1);
  for (size_t i : held_out) {
    std::vector<Points> starts = {RegressionSearch::BoxStart(boxes[i], shapes[i], box_relation_, shape_.mean())};
    for (Points& start : RegressionSearch::NearStarts(shapes[i], options.near_samples, &rng)) starts.push_back(std::move(start));
    for (const Points& start : starts) {
      const double distance = ImageDistance(images[i], search.Fit(images[i], start).shape);
      if (std::isfinite(distance)) distances.push_back(distance);
    }
  }
  std::sort(distances.begin(), distances.end());
  return std::max(levels_[0].distance_p95, distances.empty() ? 0.0 : Percentile(distances, 0.95));
}

void AsmModel::Save(const std::string& path) const {
  std::ofstream out = OpenModelForWriting(path, "ASM model");
  Save(out);
}

AsmModel AsmModel::Load(const std::string& path, const std::string& expected_scheme) {
  std::ifstream in = OpenModelForReading(path, "ASM model");
  return Load(in, expected_scheme);
}

void AsmModel::Save(std::ostream& out) const {
  BinaryWriter writer(out, "ASM model");
  writer.Header(kMagic, kFormatVersion, scheme_name());
  writer.Value<double>(crop_layout_.reference_size());
  writer.Value<int32_t>(static_cast<int32_t>(levels_.size()));
  writer.Value<int32_t>(profile_half_length_);
  writer.Value<int32_t>(num_training_images_);
  shape_.Save(out);
  WriteBoxRelation(&writer, box_relation_);
  for (const ContourNeighbours& n : neighbours_) {
    writer.Value<int32_t>(n.previous);
    writer.Value<int32_t>(n.next);
  }
  for (const AsmLevel& level : levels_) {
    writer.Matrix(level.profile_mean);
    writer.Matrix(level.profile_inverse_covariance);
    writer.Value<double>(level.distance_median);
    writer.Value<double>(level.distance_p95);
  }
  writer.Value<int32_t>(regression_ ? kSearchRegression : kSearchProfiles);
  if (regression_) {
    regression_->Save(&writer);
    writer.Value<double>(regression_fit_distance_p95_);
  }
  writer.Finish();
}

AsmModel AsmModel::Load(std::istream& in, const std::string& expected_scheme) {
  BinaryReader reader(in, "ASM model");
  const int32_t version = reader.Header(kMagic, 1, kFormatVersion, expected_scheme);
  AsmModel model;
  const double reference_size = reader.Value<double>("reference size");
  const int32_t levels = reader.Value<int32_t>("level count");
  model.profile_half_length_ = reader.Value<int32_t>("profile half length");
  model.num_training_images_ = reader.Value<int32_t>("training image count");
  AsmTrainingOptions check;
  check.reference_size = reference_size;
  check.levels = levels;
  check.profile_half_length = model.profile_half_length_;
  if (!check.Check(nullptr) || model.num_training_images_ < 2) reader.Fail("bad reference size, level count or profile length");
  model.shape_ = ShapeModel::Load(in, expected_scheme);
  model.box_relation_ = ReadBoxRelation(&reader);
  const int points = model.shape_.num_points();
  model.neighbours_.resize(static_cast<size_t>(points));
  for (ContourNeighbours& n : model.neighbours_) {
    n.previous = reader.Value<int32_t>("contour neighbours");
    n.next = reader.Value<int32_t>("contour neighbours");
    if (n.previous < 0 || n.previous >= points || n.next < 0 || n.next >= points || n.previous == n.next)
      reader.Fail("contour neighbour out of range");
  }
  model.crop_layout_ = FaceCropLayout(model.shape_.mean(), reference_size, levels, kCropMargin);
  CheckCropLayout(reader, model.crop_layout_);
  model.levels_.resize(static_cast<size_t>(levels));
  const int d = model.profile_length();
  for (AsmLevel& level : model.levels_) {
    level.profile_mean = reader.Matrix<float>("profile means", d, points);
    level.profile_inverse_covariance = reader.Matrix<float>("profile covariances", d, static_cast<int64_t>(d) * points);
    level.distance_median = reader.Value<double>("distance statistics");
    level.distance_p95 = reader.Value<double>("distance statistics");
    if (!(level.distance_p95 > 0)) reader.Fail("bad distance statistics");
  }
  if (version >= 2) {
    const int32_t search = reader.Value<int32_t>("search kind");
    if (search != kSearchProfiles && search != kSearchRegression) reader.Fail("unknown search kind " + std::to_string(search));
    if (search == kSearchRegression) {
      model.regression_ = RegressionSearch::Load(&reader, model.shape_.mean());
      model.regression_fit_distance_p95_ = reader.Value<double>("regression fit distance");
      if (!(model.regression_fit_distance_p95_ >= model.levels_[0].distance_p95) || !std::isfinite(model.regression_fit_distance_p95_))
        reader.Fail("bad regression fit distance");
    }
  }
  return model;
}

}  // namespace hemiface
