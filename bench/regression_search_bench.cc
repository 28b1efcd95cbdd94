// hemiface_regression_search_bench [--faces DIR] [--stages S] [--samples K] [--lambda L]
//     [--cell PX] [--scale RMS] [--test-start box|near] [--train-near N]
//
// A measured prototype for issue 21 (generic models that work across people): a learnt,
// discriminative search over gradient-orientation features (a supervised-descent cascade,
// Xiong & De la Torre 2013), on the split of hemiface_generic_models_bench
// (../shared/data/faces68/train sorted, every 5th image held out) and from the same start (the
// model's mean shape placed in the dlib HOG detector's box through the measured box
// relation). Per stage: each face is warped by the similarity that takes its current shape
// onto the mean shape (RMS size --scale px), every landmark gets a histogram of gradient
// orientations (8 unsigned bins) in each of 3 x 3 cells of --cell px around it (72 values,
// L2-normalised, clipped at 0.2, renormalised), and one ridge regression (--lambda) maps all
// 68 of them to the shape's update in that frame. Training starts: each detected training
// face's own start and --samples - 1 more, moved by 5% of the face's size, scaled by 5% and
// rotated by 5 degrees (sd). `--test-start near` starts the held-out faces instead from their
// true shape moved by 3% of the face's size, scaled by 3% and rotated by 3 degrees (sd), as
// the previous frame's landmarks would start a tracker: whether stages trained from the box
// keep a start that is already close; `--train-near N` adds N such starts per training face to
// the training samples. Prints per stage the held-out faces' mean and median NME
// (mean point error / outer-eye-corner distance) and failure rate (NME > 0.08), and the
// training and fit times. Not a tracker yet: it measures whether this search meets the
// issue's bar (mean NME <= 0.06, failures <= 15%) before it becomes the ASM's search.
// Asserts nothing.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "backends/common/face_detector.h"
#include "bench/faces68_split.h"
#include "bench/machine.h"
#include "framework/landmark_scheme.h"
#include "framework/shape_model.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace {

using hemiface::Points;
using hemiface::bench::Nme;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// dst ~ a * src + t, a = scale * rotation (least squares).
struct Similarity {
  Eigen::Matrix2d a = Eigen::Matrix2d::Identity();
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  Points Apply(const Points& p) const { return ((p * a.transpose()).rowwise() + t.transpose()); }
  Similarity Inverse() const {
    Similarity inv;
    inv.a = a.inverse();
    inv.t = -inv.a * t;
    return inv;
  }
};

Similarity Fit(const Points& src, const Points& dst) {
  const Eigen::RowVector2d ms = src.colwise().mean(), md = dst.colwise().mean();
  const Points s = src.rowwise() - ms, d = dst.rowwise() - md;
  const double norm = s.squaredNorm();
  const double p = (s.col(0).cwiseProduct(d.col(0)) + s.col(1).cwiseProduct(d.col(1))).sum() / norm;
  const double q = (s.col(0).cwiseProduct(d.col(1)) - s.col(1).cwiseProduct(d.col(0))).sum() / norm;
  Similarity sim;
  sim.a << p, -q, q, p;
  sim.t = md.transpose() - sim.a * ms.transpose();
  return sim;
}

struct Settings {
  int stages = 4, samples = 4, cell = 8;
  double lambda = 50, scale = 40;
  static constexpr int kCanvas = 200, kBins = 8, kCells = 3;
  int Features(int points) const { return points * kCells * kCells * kBins + 1; }
};

// The face's grey image warped by `to_canvas`, and its gradients' magnitude and orientation bin.
struct Canvas {
  cv::Mat magnitude, bin;  // CV_32F, CV_8U
};

Canvas MakeCanvas(const cv::Mat& grey, const Similarity& to_canvas) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << to_canvas.a(0, 0), to_canvas.a(0, 1), to_canvas.t(0), to_canvas.a(1, 0),
                     to_canvas.a(1, 1), to_canvas.t(1));
  cv::Mat warped, gx, gy;
  cv::warpAffine(grey, warped, m, cv::Size(Settings::kCanvas, Settings::kCanvas), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  warped.convertTo(warped, CV_32F);
  cv::Sobel(warped, gx, CV_32F, 1, 0, 3);
  cv::Sobel(warped, gy, CV_32F, 0, 1, 3);
  Canvas c;
  c.magnitude.create(warped.size(), CV_32F);
  c.bin.create(warped.size(), CV_8U);
  for (int y = 0; y < warped.rows; ++y)
    for (int x = 0; x < warped.cols; ++x) {
      const float dx = gx.at<float>(y, x), dy = gy.at<float>(y, x);
      c.magnitude.at<float>(y, x) = std::sqrt(dx * dx + dy * dy);
      double angle = std::atan2(dy, dx);
      if (angle < 0) angle += M_PI;
      c.bin.at<uint8_t>(y, x) = static_cast<uint8_t>(std::min(Settings::kBins - 1, static_cast<int>(angle / M_PI * Settings::kBins)));
    }
  return c;
}

// The features of `shape` (canvas coordinates) on `canvas`, into `out` (Features() values).
void Describe(const Canvas& canvas, const Points& shape, const Settings& s, double* out) {
  const int per_point = Settings::kCells * Settings::kCells * Settings::kBins;
  const int half = Settings::kCells * s.cell / 2;
  for (int i = 0; i < shape.rows(); ++i) {
    double* f = out + i * per_point;
    std::fill(f, f + per_point, 0.0);
    const int x0 = static_cast<int>(std::lround(shape(i, 0))) - half, y0 = static_cast<int>(std::lround(shape(i, 1))) - half;
    for (int cy = 0; cy < Settings::kCells; ++cy)
      for (int cx = 0; cx < Settings::kCells; ++cx) {
        double* h = f + (cy * Settings::kCells + cx) * Settings::kBins;
        for (int y = y0 + cy * s.cell; y < y0 + (cy + 1) * s.cell; ++y) {
          if (y < 0 || y >= Settings::kCanvas) continue;
          for (int x = x0 + cx * s.cell; x < x0 + (cx + 1) * s.cell; ++x) {
            if (x < 0 || x >= Settings::kCanvas) continue;
            h[canvas.bin.at<uint8_t>(y, x)] += canvas.magnitude.at<float>(y, x);
          }
        }
      }
    Eigen::Map<Eigen::VectorXd> v(f, per_point);
    for (int pass = 0; pass < 2; ++pass) {
      const double n = v.norm();
      if (n > 0) v /= n;
      if (pass == 0) v = v.cwiseMin(0.2);
    }
  }
  out[shape.rows() * per_point] = 1.0;  // bias
}

struct Sample {
  int image;
  Points shape;  // current, image coordinates
};

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/faces68/train", test_start = "box";
  int train_near = 0;
  Settings s;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--faces") dir = value;
    else if (flag == "--stages") s.stages = std::stoi(value);
    else if (flag == "--samples") s.samples = std::stoi(value);
    else if (flag == "--lambda") s.lambda = std::stod(value);
    else if (flag == "--cell") s.cell = std::stoi(value);
    else if (flag == "--scale") s.scale = std::stod(value);
    else if (flag == "--test-start" && (value == "box" || value == "near")) test_start = value;
    else if (flag == "--train-near") train_near = std::stoi(value);
    else {
      std::cerr << "unknown option " << flag << "\n";
      return 2;
    }
  }
  std::vector<hemiface::bench::Faces68Face> faces;
  if (!hemiface::bench::LoadFaces68Split(dir, &faces)) return 77;
  std::vector<cv::Mat> images, greys;
  std::vector<Points> shapes;
  std::vector<bool> held_out;
  for (const hemiface::bench::Faces68Face& f : faces) {
    images.push_back(f.image);
    cv::Mat grey;
    cv::cvtColor(f.image, grey, cv::COLOR_BGR2GRAY);
    greys.push_back(grey);
    shapes.push_back(f.shape);
    held_out.push_back(f.held_out);
  }
  std::printf("machine: %s, %u threads\n", hemiface::bench::CpuModel().c_str(), std::thread::hardware_concurrency());
  std::printf("settings: %d stages, %d samples per training face and %d near its truth, lambda %g, cells of %d px, mean shape at RMS %g px\n",
              s.stages, s.samples, train_near, s.lambda, s.cell, s.scale);

  std::vector<cv::Mat> train_images;
  std::vector<Points> train_shapes;
  for (size_t i = 0; i < images.size(); ++i)
    if (!held_out[i]) {
      train_images.push_back(images[i]);
      train_shapes.push_back(shapes[i]);
    }
  hemiface::FaceDetector detector{hemiface::FaceDetectorOptions()};
  const hemiface::FaceBoxRelation relation = hemiface::MeasureFaceBoxRelation(&detector, train_images, train_shapes);
  const hemiface::ShapeModel shape_model =
      hemiface::ShapeModel::Train(train_shapes, hemiface::LandmarkScheme::IBug68(), hemiface::ShapeModelOptions());
  const Points mean = shape_model.mean() * s.scale;
  const Points target = mean.rowwise() + Eigen::RowVector2d(Settings::kCanvas / 2.0, Settings::kCanvas / 2.0);

  // Starts: the mean shape in the detector's box, as every model of the generic bench starts.
  std::vector<Sample> train, test;
  std::mt19937 rng(20261217);
  std::normal_distribution<double> jitter(0, 0.05), angle(0, 5 * M_PI / 180);
  int missed[2] = {0, 0};
  for (size_t i = 0; i < images.size(); ++i) {
    const hemiface::FaceBox* best = nullptr;
    const std::vector<hemiface::FaceBox> boxes = detector.DetectAll(images[i]);
    best = hemiface::BestOverlap(boxes, relation.Apply(shapes[i]), 0.3);
    if (!best) {
      ++missed[held_out[i] ? 1 : 0];
      continue;
    }
    const Points start = relation.Place(*best, shape_model.mean());
    // `shape` moved, scaled and rotated at random by `amount` (of its size, 1, radians) sd.
    auto moved = [&](const Points& shape, double amount) {
      const Eigen::RowVector2d centre = shape.colwise().mean();
      const double size = std::sqrt((shape.rowwise() - centre).squaredNorm() / static_cast<double>(shape.rows()));
      const double scale = 1 + amount * jitter(rng) / 0.05, theta = amount * angle(rng) / 0.05;
      Eigen::Matrix2d r;
      r << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
      const Eigen::RowVector2d shift(amount * jitter(rng) / 0.05 * size, amount * jitter(rng) / 0.05 * size);
      return Points(((shape.rowwise() - centre) * (scale * r).transpose()).rowwise() + (centre + shift));
    };
    if (held_out[i]) {
      test.push_back({static_cast<int>(i), test_start == "near" ? moved(shapes[i], 0.03) : start});
      continue;
    }
    train.push_back({static_cast<int>(i), start});
    for (int k = 1; k < s.samples; ++k) train.push_back({static_cast<int>(i), moved(start, 0.05)});
    for (int k = 0; k < train_near; ++k) train.push_back({static_cast<int>(i), moved(shapes[i], 0.03)});
  }
  std::printf("faces68: %zu training samples (%d training faces missed by the detector), %zu held-out faces (%d missed)\n",
              train.size(), missed[0], test.size(), missed[1]);

  auto report = [&](const char* label, const std::vector<Sample>& samples, double ms) {
    std::vector<double> nme;
    for (const Sample& x : samples) nme.push_back(Nme(x.shape, shapes[static_cast<size_t>(x.image)]));
    std::vector<double> sorted = nme;
    std::sort(sorted.begin(), sorted.end());
    double mean_nme = 0;
    int failures = 0;
    for (double v : nme) {
      mean_nme += v / static_cast<double>(nme.size());
      failures += v > 0.08;
    }
    std::printf("%-22s held-out faces %zu  mean NME %.4f  median %.4f  failures %5.1f%%  fit %.2f ms/face\n", label, nme.size(),
                mean_nme, sorted[sorted.size() / 2], 100.0 * failures / static_cast<double>(nme.size()), ms);
  };
  report(test_start == "near" ? "near the truth (start)" : "detector box (start)", test, 0);

  const int d = s.Features(68);
  double fit_ms = 0;
  const auto training_start = Clock::now();
  for (int stage = 0; stage < s.stages; ++stage) {
    // Features and targets in each sample's canvas.
    Eigen::MatrixXd phi(static_cast<Eigen::Index>(train.size()), d), delta(static_cast<Eigen::Index>(train.size()), 136);
    std::vector<Similarity> to_canvas(train.size());
    for (size_t k = 0; k < train.size(); ++k) {
      to_canvas[k] = Fit(train[k].shape, target);
      const Canvas canvas = MakeCanvas(greys[static_cast<size_t>(train[k].image)], to_canvas[k]);
      const Points current = to_canvas[k].Apply(train[k].shape);
      Eigen::VectorXd f(d);
      Describe(canvas, current, s, f.data());
      phi.row(static_cast<Eigen::Index>(k)) = f.transpose();
      const Points truth = to_canvas[k].Apply(shapes[static_cast<size_t>(train[k].image)]);
      const Points step = truth - current;
      for (int i = 0; i < 68; ++i) {
        delta(static_cast<Eigen::Index>(k), 2 * i) = step(i, 0);
        delta(static_cast<Eigen::Index>(k), 2 * i + 1) = step(i, 1);
      }
    }
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(d, d);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(phi.transpose());
    gram.diagonal().array() += s.lambda;
    const Eigen::MatrixXd w = gram.selfadjointView<Eigen::Lower>().llt().solve(phi.transpose() * delta);  // d x 136
    // Apply to the training samples (the next stage learns from where this one leaves them)
    // and to the held-out faces.
    auto advance = [&](std::vector<Sample>* samples) {
      for (Sample& x : *samples) {
        const Similarity to = Fit(x.shape, target);
        const Canvas canvas = MakeCanvas(greys[static_cast<size_t>(x.image)], to);
        Points current = to.Apply(x.shape);
        Eigen::VectorXd f(d);
        Describe(canvas, current, s, f.data());
        const Eigen::VectorXd step = w.transpose() * f;
        for (int i = 0; i < 68; ++i) current.row(i) += Eigen::RowVector2d(step(2 * i), step(2 * i + 1));
        x.shape = to.Inverse().Apply(current);
      }
    };
    advance(&train);
    const auto fit_start = Clock::now();
    advance(&test);
    fit_ms += 1000 * Seconds(Clock::now() - fit_start) / static_cast<double>(test.size());
    char label[32];
    std::snprintf(label, sizeof(label), "after stage %d", stage + 1);
    report(label, test, fit_ms);
    std::printf("  (training so far %.1f s)\n", Seconds(Clock::now() - training_start));
    std::fflush(stdout);
  }
  // The last shape through the shape model (nearest plausible shape).
  for (Sample& x : test) x.shape = shape_model.Constrain(x.shape);
  report("shape model", test, fit_ms);
  return 0;
}
