// hemiface_regression_search_bench [--faces DIR] [--stages S] [--samples K] [--train-near N]
//     [--lambda L] [--cell PX] [--scale RMS] [--test-start box|near] [--mirror 0|1]
//
// The ASM's learnt search (backends/asm/regression_search.h, a supervised-descent cascade
// over gradient-orientation features) stage by stage, on the split of
// hemiface_generic_models_bench (../shared/data/faces68/train sorted, every 5th image held
// out) and from the same start (the model's mean shape placed in the dlib HOG detector's box
// through the measured box relation). The options are RegressionSearchOptions': --samples
// starts per training face around its box (box_samples), --train-near N starts near its truth
// (near_samples), --lambda, --cell, --scale (canvas_scale); --mirror 1 adds every training
// face's mirror (points relabelled), as `hemiface train --augment mirror` does.
// `--test-start near` starts the held-out faces instead from their true shape moved by 3% of
// the face's size, scaled by 3% and rotated by 3 degrees (sd), as the previous frame's
// landmarks would start a tracker. Prints, after each stage, the held-out faces' mean and
// median NME (mean point error / outer-eye-corner distance), failure rate (NME > 0.08) and
// the fit's time per face, then the training time. Asserts nothing.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "backends/asm/regression_search.h"
#include "backends/common/face_detector.h"
#include "backends/common/shape_model.h"
#include "bench/faces68_split.h"
#include "bench/machine.h"
#include "framework/geometry/landmark_scheme.h"

namespace {

using hemiface::Points;
using hemiface::bench::Nme;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

void Report(const char* label, const std::vector<Points>& fitted, const std::vector<Points>& truth, double ms) {
  std::vector<double> nme;
  for (size_t k = 0; k < fitted.size(); ++k) nme.push_back(Nme(fitted[k], truth[k]));
  std::vector<double> sorted = nme;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  int failures = 0;
  for (double v : nme) {
    mean += v / static_cast<double>(nme.size());
    failures += v > 0.08;
  }
  std::printf("%-24s held-out faces %zu  mean NME %.4f  median %.4f  failures %5.1f%%  fit %.2f ms/face\n", label, nme.size(), mean,
              sorted[sorted.size() / 2], 100.0 * failures / static_cast<double>(nme.size()), ms);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/faces68/train", test_start = "box";
  bool mirror = false;
  hemiface::RegressionSearchOptions options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--faces") dir = value;
    else if (flag == "--stages") options.stages = std::stoi(value);
    else if (flag == "--samples") options.box_samples = std::stoi(value);
    else if (flag == "--train-near") options.near_samples = std::stoi(value);
    else if (flag == "--lambda") options.lambda = std::stod(value);
    else if (flag == "--cell") options.cell = std::stoi(value);
    else if (flag == "--scale") options.canvas_scale = std::stod(value);
    else if (flag == "--mirror") mirror = value == "1";
    else if (flag == "--test-start" && (value == "box" || value == "near")) test_start = value;
    else {
      std::cerr << "unknown option " << flag << "\n";
      return 2;
    }
  }
  std::string error;
  if (!options.Check(&error)) {
    std::cerr << error << "\n";
    return 2;
  }
  std::vector<hemiface::bench::Faces68Face> faces;
  if (!hemiface::bench::LoadFaces68Split(dir, &faces)) return 77;
  const hemiface::LandmarkScheme scheme = hemiface::LandmarkScheme::IBug68();
  const hemiface::bench::Faces68Sets sets = hemiface::bench::SplitSets(faces, mirror);
  const std::vector<cv::Mat>& train_images = sets.train_images;
  const std::vector<cv::Mat>& test_images = sets.test_images;
  const std::vector<Points>& train_shapes = sets.train_shapes;
  const std::vector<Points>& test_shapes = sets.test_shapes;
  std::printf("machine: %s, %u threads\n", hemiface::bench::CpuModel().c_str(), std::thread::hardware_concurrency());
  std::printf("settings: %d stages, %d starts per training face around its box and %d near its truth, lambda %g, cells of %d px, "
              "mean shape at RMS %g px, mirrors %s\n",
              options.stages, options.box_samples, options.near_samples, options.lambda, options.cell, options.canvas_scale,
              mirror ? "added" : "not added");

  hemiface::FaceDetector detector{hemiface::FaceDetectorOptions()};
  const hemiface::FaceBoxRelation relation = hemiface::MeasureFaceBoxRelation(&detector, train_images, train_shapes);
  const hemiface::ShapeModel shape_model = hemiface::ShapeModel::Train(train_shapes, scheme, hemiface::ShapeModelOptions());
  std::vector<std::optional<hemiface::FaceBox>> detections;
  for (size_t i = 0; i < train_images.size(); ++i) {
    const std::vector<hemiface::FaceBox> boxes = detector.DetectAll(train_images[i]);
    const hemiface::FaceBox* best = hemiface::BestOverlap(boxes, relation.Apply(train_shapes[i]), 0.3);
    detections.push_back(best ? std::optional<hemiface::FaceBox>(*best) : std::nullopt);
  }
  const auto missed_training = std::count(detections.begin(), detections.end(), std::nullopt);

  // Held-out starts: the mean shape in the detector's box, or near the truth.
  std::vector<Points> starts, truths;
  std::vector<cv::Mat> scored_images;
  std::mt19937 rng(20261217);
  int missed = 0;
  for (size_t i = 0; i < test_images.size(); ++i) {
    const std::vector<hemiface::FaceBox> boxes = detector.DetectAll(test_images[i]);
    const hemiface::FaceBox* best = hemiface::BestOverlap(boxes, relation.Apply(test_shapes[i]), 0.3);
    if (!best) {
      ++missed;
      continue;
    }
    truths.push_back(test_shapes[i]);
    scored_images.push_back(test_images[i]);
    if (test_start == "box") {
      starts.push_back(relation.Place(*best, shape_model.mean()));
      continue;
    }
    starts.push_back(hemiface::RegressionSearch::NearStarts(test_shapes[i], 1, &rng)[0]);
  }
  std::printf("faces68: %zu training faces (%lld missed by the detector: started from the relation's box), %zu held-out faces (%d "
              "missed: not scored)\n",
              train_images.size(), static_cast<long long>(missed_training), truths.size(), missed);
  Report(test_start == "near" ? "near the truth (start)" : "detector box (start)", starts, truths, 0);

  const auto training_start = Clock::now();
  const hemiface::RegressionSearch search = hemiface::RegressionSearch::Train(
      train_images, train_shapes, detections, relation, shape_model.mean(), options,
      [](const std::string& line) { std::printf("  training: %s\n", line.c_str()); std::fflush(stdout); });
  std::printf("trained in %.1f s on %d samples; last stage's update over them: median %.2f, p95 %.2f canvas px\n",
              Seconds(Clock::now() - training_start), search.num_training_samples(), search.last_update_median(),
              search.last_update_p95());
  for (int stages = 1; stages <= search.num_stages(); ++stages) {
    std::vector<Points> fitted;
    const auto fit_start = Clock::now();
    for (size_t k = 0; k < starts.size(); ++k) fitted.push_back(search.Fit(scored_images[k], starts[k], stages).shape);
    char label[40];
    std::snprintf(label, sizeof(label), "after stage %d", stages);
    Report(label, fitted, truths, 1000 * Seconds(Clock::now() - fit_start) / static_cast<double>(starts.size()));
  }
  return 0;
}
