#include "backends/asm/regression_search.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "framework/geometry/procrustes.h"
#include "framework/stats/descriptive.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr int kPerPoint = RegressionSearch::kCells * RegressionSearch::kCells * RegressionSearch::kBins;

// The similarity that takes `shape` onto `target`, and its inverse applied to canvas points.
struct ToCanvas {
  ProcrustesResult fit;
  Points Back(const Points& canvas) const {
    // canvas = s R p + t  =>  p = R^T (canvas - t) / s
    return ((canvas.rowwise() - fit.translation.transpose()) * fit.rotation) / fit.scale;
  }
};

ToCanvas Align(const Points& shape, const Points& target) { return {AlignProcrustes(shape, target, Eigen::VectorXd(), SimilarityOptions())}; }

// The shape `to` aligned, moved by a stage's `step` (x0, y0, x1, y1, ... in the canvas), back
// in image coordinates.
Points Stepped(const ToCanvas& to, const Eigen::VectorXf& step) {
  Points moved = to.fit.aligned;
  for (Eigen::Index i = 0; i < moved.rows(); ++i) moved.row(i) += Eigen::RowVector2d(step(2 * i), step(2 * i + 1));
  return to.Back(moved);
}

// The gradients of `image` warped into the canvas: magnitude (CV_32F) and orientation bin (CV_8U).
struct Canvas {
  cv::Mat magnitude, bin;
};

Canvas MakeCanvas(const cv::Mat& image, const ToCanvas& to) {
  const Eigen::Matrix2d a = to.fit.scale * to.fit.rotation;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << a(0, 0), a(0, 1), to.fit.translation.x(), a(1, 0), a(1, 1), to.fit.translation.y());
  const cv::Size size(RegressionSearch::kCanvas, RegressionSearch::kCanvas);
  cv::Mat warped, grey, gx, gy, angle;
  cv::warpAffine(image, warped, m, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (warped.channels() == 3) cv::cvtColor(warped, grey, cv::COLOR_BGR2GRAY);
  else if (warped.channels() == 4) cv::cvtColor(warped, grey, cv::COLOR_BGRA2GRAY);
  else grey = warped;
  grey.convertTo(grey, CV_32F);
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
  Canvas c;
  cv::cartToPolar(gx, gy, c.magnitude, angle, true);  // degrees in [0, 360)
  c.bin.create(size, CV_8U);
  for (int y = 0; y < size.height; ++y) {
    const float* a_row = angle.ptr<float>(y);
    uint8_t* b_row = c.bin.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      float unsigned_angle = a_row[x] >= 180.0f ? a_row[x] - 180.0f : a_row[x];
      b_row[x] = static_cast<uint8_t>(std::min(RegressionSearch::kBins - 1, static_cast<int>(unsigned_angle / 180.0f * RegressionSearch::kBins)));
    }
  }
  return c;
}

// The features of `shape` (canvas coordinates) into `out` (num_features values, the last the bias).
void Describe(const Canvas& canvas, const Points& shape, int cell, float* out) {
  const int half = RegressionSearch::kCells * cell / 2;
  for (Eigen::Index i = 0; i < shape.rows(); ++i) {
    float* f = out + i * kPerPoint;
    std::fill(f, f + kPerPoint, 0.0f);
    const int x0 = static_cast<int>(std::lround(shape(i, 0))) - half, y0 = static_cast<int>(std::lround(shape(i, 1))) - half;
    for (int cy = 0; cy < RegressionSearch::kCells; ++cy)
      for (int cx = 0; cx < RegressionSearch::kCells; ++cx) {
        float* h = f + (cy * RegressionSearch::kCells + cx) * RegressionSearch::kBins;
        for (int y = std::max(0, y0 + cy * cell); y < std::min(RegressionSearch::kCanvas, y0 + (cy + 1) * cell); ++y) {
          const float* magnitude = canvas.magnitude.ptr<float>(y);
          const uint8_t* bin = canvas.bin.ptr<uint8_t>(y);
          for (int x = std::max(0, x0 + cx * cell); x < std::min(RegressionSearch::kCanvas, x0 + (cx + 1) * cell); ++x)
            h[bin[x]] += magnitude[x];
        }
      }
    Eigen::Map<Eigen::VectorXf> v(f, kPerPoint);
    for (int pass = 0; pass < 2; ++pass) {
      const float n = v.norm();
      if (n > 0) v /= n;
      if (pass == 0) v = v.cwiseMin(0.2f);
    }
  }
  out[shape.rows() * kPerPoint] = 1.0f;
}

// `shape` moved, scaled and rotated at random: shift sd `amount` of its RMS size, scale sd
// `amount`, rotation sd `amount` * 100 degrees (0.05: 5%, 5%, 5 degrees).
Points Moved(const Points& shape, double amount, std::mt19937* rng) {
  std::normal_distribution<double> unit(0, 1);
  const Eigen::RowVector2d centre = shape.colwise().mean();
  const double size = RmsSize(shape);
  const double scale = 1 + amount * unit(*rng), theta = amount * 100 * M_PI / 180 * unit(*rng);
  Eigen::Matrix2d r;
  r << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
  const Eigen::RowVector2d shift(amount * unit(*rng) * size, amount * unit(*rng) * size);
  return ((shape.rowwise() - centre) * (scale * r).transpose()).rowwise() + (centre + shift);
}

double RmsOf(const Eigen::VectorXf& step) { return std::sqrt(static_cast<double>(step.squaredNorm()) / (static_cast<double>(step.size()) / 2)); }

}  // namespace

Points RegressionSearch::BoxStart(const std::optional<FaceBox>& detection, const Points& truth, const FaceBoxRelation& relation,
                                  const Points& mean) {
  return relation.Place(detection ? *detection : relation.Apply(truth), mean);
}

std::vector<Points> RegressionSearch::NearStarts(const Points& truth, int count, std::mt19937* rng) {
  std::vector<Points> starts;
  for (int k = 0; k < count; ++k) starts.push_back(Moved(truth, 0.03, rng));
  return starts;
}

bool RegressionSearchOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "asm: " + what;
    return false;
  };
  if (stages < 1 || stages > 10) return fail("regression stages must be in [1, 10], got " + std::to_string(stages));
  if (box_samples < 1 || box_samples > 20) return fail("regression box samples must be in [1, 20], got " + std::to_string(box_samples));
  if (near_samples < 0 || near_samples > 20) return fail("regression near samples must be in [0, 20], got " + std::to_string(near_samples));
  if (!(lambda > 0 && std::isfinite(lambda))) return fail("regression lambda must be > 0");
  if (cell < 2 || cell > 16) return fail("regression cell must be in [2, 16] px, got " + std::to_string(cell));
  if (!(canvas_scale >= 20 && canvas_scale <= 60)) return fail("regression canvas scale must be in [20, 60] px");
  return true;
}

RegressionSearch RegressionSearch::Train(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                                         const std::vector<std::optional<FaceBox>>& detections, const FaceBoxRelation& relation,
                                         const Points& mean, const RegressionSearchOptions& options,
                                         const std::function<void(const std::string&)>& progress) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (images.size() != shapes.size() || detections.size() != shapes.size())
    throw Error(ErrorKind::kData, "asm: images, shapes and detections differ in number");
  std::vector<Start> starts;
  std::mt19937 rng(options.seed);
  for (size_t i = 0; i < images.size(); ++i) {
    const Points start = BoxStart(detections[i], shapes[i], relation, mean);
    starts.push_back({i, start});
    for (int k = 1; k < options.box_samples; ++k) starts.push_back({i, Moved(start, 0.05, &rng)});
    for (Points& near : NearStarts(shapes[i], options.near_samples, &rng)) starts.push_back({i, std::move(near)});
  }
  return TrainFromStarts(images, shapes, std::move(starts), mean, options, progress);
}

RegressionSearch RegressionSearch::TrainFromStarts(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                                                   std::vector<Start> samples, const Points& mean,
                                                   const RegressionSearchOptions& options,
                                                   const std::function<void(const std::string&)>& progress) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (images.size() != shapes.size()) throw Error(ErrorKind::kData, "regression search: images and shapes differ in number");
  if (samples.empty()) throw Error(ErrorKind::kData, "regression search: no training starts");
  for (const Start& x : samples)
    if (x.image >= images.size() || x.shape.rows() != mean.rows() || shapes[x.image].rows() != mean.rows())
      throw Error(ErrorKind::kData, "regression search: a start names no image or has the wrong number of points");
  RegressionSearch search;
  search.options_ = options;
  search.num_points_ = static_cast<int>(mean.rows());
  search.target_ = (mean * options.canvas_scale).rowwise() + Eigen::RowVector2d(kCanvas / 2.0, kCanvas / 2.0);
  search.training_samples_ = static_cast<int>(samples.size());
  const Eigen::Index n = static_cast<Eigen::Index>(samples.size());
  const int d = search.num_features(), outputs = 2 * search.num_points_;
  const auto started = std::chrono::steady_clock::now();
  std::vector<double> last_updates(samples.size());
  std::vector<ToCanvas> to_canvas(samples.size());
  for (int stage = 0; stage < options.stages; ++stage) {
    // Features and the update to the truth of every sample, in its canvas.
    Eigen::MatrixXf phi(n, d);
    Eigen::MatrixXd delta(n, outputs);
    cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& range) {
      Eigen::VectorXf f(d);
      for (int k = range.start; k < range.end; ++k) {
        const Start& x = samples[static_cast<size_t>(k)];
        ToCanvas& to = to_canvas[static_cast<size_t>(k)];
        to = Align(x.shape, search.target_);
        Describe(MakeCanvas(images[x.image], to), to.fit.aligned, options.cell, f.data());
        phi.row(k) = f.transpose();
        const Points truth = (shapes[x.image] * (to.fit.scale * to.fit.rotation).transpose()).rowwise() + to.fit.translation.transpose();
        const Points step = truth - to.fit.aligned;
        for (int i = 0; i < search.num_points_; ++i) {
          delta(k, 2 * i) = step(i, 0);
          delta(k, 2 * i + 1) = step(i, 1);
        }
      }
    });
    // Ridge: W = (Phi^T Phi + lambda I)^-1 Phi^T Delta, solved through the smaller of the two
    // Gram matrices (with fewer samples than features, W = Phi^T (Phi Phi^T + lambda I)^-1 Delta,
    // the same W).
    const Eigen::MatrixXd phi_d = phi.cast<double>();
    if (options.local) {
      // Each landmark's update from its own features (and the bias) alone: no shape prior.
      Eigen::MatrixXf w = Eigen::MatrixXf::Zero(d, outputs);
      for (int i = 0; i < search.num_points_; ++i) {
        Eigen::MatrixXd local(n, kPerPoint + 1);
        local.leftCols(kPerPoint) = phi_d.middleCols(i * kPerPoint, kPerPoint);
        local.col(kPerPoint) = phi_d.col(d - 1);
        Eigen::MatrixXd gram = local.transpose() * local;
        gram.diagonal().array() += options.lambda;
        const Eigen::MatrixXd wi = gram.llt().solve(local.transpose() * delta.middleCols(2 * i, 2));
        w.block(i * kPerPoint, 2 * i, kPerPoint, 2) = wi.topRows(kPerPoint).cast<float>();
        w.block(d - 1, 2 * i, 1, 2) = wi.bottomRows(1).cast<float>();
      }
      search.stages_.push_back(std::move(w));
    } else if (n < d) {
      Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(n, n);
      gram.selfadjointView<Eigen::Lower>().rankUpdate(phi_d);
      gram.diagonal().array() += options.lambda;
      search.stages_.push_back((phi_d.transpose() * gram.selfadjointView<Eigen::Lower>().llt().solve(delta)).cast<float>());
    } else {
      Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(d, d);
      gram.selfadjointView<Eigen::Lower>().rankUpdate(phi_d.transpose());
      gram.diagonal().array() += options.lambda;
      search.stages_.push_back(gram.selfadjointView<Eigen::Lower>().llt().solve(phi_d.transpose() * delta).cast<float>());
    }
    // The next stage learns from where this one leaves the samples.
    const Eigen::MatrixXf& w = search.stages_.back();
    cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k) {
        const Eigen::VectorXf step = w.transpose() * phi.row(k).transpose();
        last_updates[static_cast<size_t>(k)] = RmsOf(step);
        samples[static_cast<size_t>(k)].shape = Stepped(to_canvas[static_cast<size_t>(k)], step);
      }
    });
    if (progress) {
      double error_px = 0;
      for (const Start& x : samples) error_px += std::sqrt((x.shape - shapes[x.image]).rowwise().squaredNorm().mean());
      char line[160];
      std::snprintf(line, sizeof(line), "regression stage %d of %d: %lld samples, RMS error %.2f px (%.0f s)", stage + 1,
                    options.stages, static_cast<long long>(n), error_px / static_cast<double>(n),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
      progress(line);
    }
  }
  std::sort(last_updates.begin(), last_updates.end());
  search.last_update_median_ = Percentile(last_updates, 0.5);
  search.last_update_p95_ = Percentile(last_updates, 0.95);
  return search;
}

RegressionSearch::Result RegressionSearch::Fit(const cv::Mat& image, const Points& start, int max_stages) const {
  Result result;
  result.shape = start;
  const int count = max_stages < 0 ? num_stages() : std::min(max_stages, num_stages());
  Eigen::VectorXf f(num_features());
  for (int s = 0; s < count; ++s) {
    // A shape that has collapsed or left the numbers (a diverged fit) stops the cascade; the
    // caller's error check rejects it.
    if (!result.shape.allFinite() || RmsSize(result.shape) < 1e-3) break;
    const ToCanvas to = Align(result.shape, target_);
    Describe(MakeCanvas(image, to), to.fit.aligned, options_.cell, f.data());
    const Eigen::VectorXf step = stages_[static_cast<size_t>(s)].transpose() * f;
    result.shape = Stepped(to, step);
    result.last_update = RmsOf(step);
  }
  return result;
}

void RegressionSearch::Save(BinaryWriter* writer) const {
  writer->Value<int32_t>(options_.stages);
  writer->Value<int32_t>(options_.box_samples);
  writer->Value<int32_t>(options_.near_samples);
  writer->Value<double>(options_.lambda);
  writer->Value<int32_t>(options_.cell);
  writer->Value<double>(options_.canvas_scale);
  writer->Value<uint32_t>(options_.seed);
  writer->Value<int32_t>(training_samples_);
  writer->Value<double>(last_update_median_);
  writer->Value<double>(last_update_p95_);
  for (const Eigen::MatrixXf& w : stages_) writer->Matrix(w);
}

RegressionSearch RegressionSearch::Load(BinaryReader* reader, const Points& mean) {
  RegressionSearch search;
  RegressionSearchOptions& o = search.options_;
  o.stages = reader->Value<int32_t>("regression options");
  o.box_samples = reader->Value<int32_t>("regression options");
  o.near_samples = reader->Value<int32_t>("regression options");
  o.lambda = reader->Value<double>("regression options");
  o.cell = reader->Value<int32_t>("regression options");
  o.canvas_scale = reader->Value<double>("regression options");
  o.seed = reader->Value<uint32_t>("regression options");
  if (!o.Check(nullptr)) reader->Fail("bad regression search options");
  search.training_samples_ = reader->Value<int32_t>("regression statistics");
  search.last_update_median_ = reader->Value<double>("regression statistics");
  search.last_update_p95_ = reader->Value<double>("regression statistics");
  if (search.training_samples_ < 1 || !(search.last_update_p95_ >= 0) || !std::isfinite(search.last_update_p95_))
    reader->Fail("bad regression statistics");
  search.num_points_ = static_cast<int>(mean.rows());
  search.target_ = (mean * o.canvas_scale).rowwise() + Eigen::RowVector2d(kCanvas / 2.0, kCanvas / 2.0);
  for (int s = 0; s < o.stages; ++s) search.stages_.push_back(reader->Matrix<float>("regression stage", search.num_features(), 2 * search.num_points_));
  return search;
}

}  // namespace hemiface
