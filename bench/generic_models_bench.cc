// hemiface_generic_models_bench [--faces DIR] [--train N] [--test N] [--models aam,asm,asm-regression,dlib]
//     [--levels L] [--reference-size PX] [--texture-variance V] [--aam-features grey|igo]  (the AAM)
//     [--asm-reference-size PX] [--asm-levels L] [--asm-profile K] [--asm-search M]
//     [--asm-iterations N] [--asm-temperature T] [--regression-stages S] [--mirror 0|1]
//     [--peer-faces N] [--start box|truth|dlib]
//
// Generic (many-person) models' accuracy and speed on ../shared/data/faces68/train: the
// sorted image list is split by index, every 5th image (index % 5 == 4) held out for
// testing, the others used for training (at most --train of them, at most --test held-out
// faces). Every held-out face is fitted from the dlib HOG detector's box (faces the detector
// misses are counted, not fitted) by each model, and scored by NME: mean point-to-point
// error / distance between the outer eye corners (iBUG 36 and 45), failure when NME > 0.08.
// Prints the machine, the training times and per model: mean and median NME, failure rate,
// and fit time per face. "asm regression" is the ASM trained with its learnt search
// (`hemiface train --tracker asm --asm-fitter regression`, backends/asm/regression_search.h);
// for both ASMs the bench also counts the fits a tracker would reject as lost. `--mirror 1`
// adds every training photo's mirror (points relabelled), as `train --augment mirror` does. The detector box alone (the mean shape placed in it) is the
// baseline any model must beat. "dlib" is the pretrained dlib tracker on each image as a
// still (its own detection; it was trained on 300-W, which these images come from, so its
// numbers are optimistic; its time includes the detection). `--start truth` starts every
// model from the true shape instead (a diagnostic: how far each drifts from the truth);
// `--start dlib` from the pretrained dlib tracker's landmarks on the photo (as `measure
// --init dlib` does; from the box where dlib finds no face): what refining them does.
// The peer, OpenCV's cv::face::FacemarkAAM (bench/facemark_aam_peer.h), is trained on the same
// images and started from the same boxes through the same measured box relation; it takes
// ~4 s per face, so it fits only the first --peer-faces detected faces (default 60; 0 skips
// it), and ours are scored on the same faces for that comparison. Asserts nothing.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "backends/aam/aam_fitter.h"
#include "backends/aam/aam_model.h"
#include "backends/asm/asm_fitter.h"
#include "backends/asm/asm_model.h"
#include "backends/asm/asm_tracker.h"
#include "backends/common/face_detector.h"
#include "backends/dlib/dlib_tracker.h"
#include "bench/facemark_aam_peer.h"
#include "bench/faces68_split.h"
#include "bench/machine.h"
#include "framework/geometry/landmark_scheme.h"

namespace {

using hemiface::Points;
using hemiface::bench::CpuModel;
using hemiface::bench::Nme;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

struct Scores {
  std::vector<double> nme;
  double seconds = 0;
  void Print(const std::string& name) const {
    std::vector<double> sorted = nme;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    int failures = 0;
    for (double e : nme) {
      mean += e;
      failures += e > 0.08;
    }
    mean /= std::max<size_t>(1, nme.size());
    std::printf("%-22s faces %4zu  mean NME %.4f  median %.4f  failures %5.1f%%  fit %7.3f ms/face\n", name.c_str(), nme.size(),
                mean, sorted.empty() ? 0.0 : sorted[sorted.size() / 2], 100.0 * failures / std::max<size_t>(1, nme.size()),
                1000.0 * seconds / std::max<size_t>(1, nme.size()));
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/faces68/train";
  int max_train = 1000000, max_test = 1000000, peer_faces = 60;
  hemiface::AamTrainingOptions options;
  hemiface::AsmTrainingOptions asm_options;
  hemiface::AsmFitOptions asm_fit;
  std::string models = "aam,asm,asm-regression,dlib";
  bool mirror = false;
  std::string start_from = "box";  // or "truth": a diagnostic (how far each model drifts from the true shape)
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--faces") dir = value;
    else if (flag == "--train") max_train = std::stoi(value);
    else if (flag == "--test") max_test = std::stoi(value);
    else if (flag == "--levels") options.levels = std::stoi(value);
    else if (flag == "--reference-size") options.reference_size = std::stod(value);
    else if (flag == "--texture-variance") options.texture_variance_kept = std::stod(value);
    else if (flag == "--aam-features") options.features = value;
    else if (flag == "--peer-faces") peer_faces = std::stoi(value);
    else if (flag == "--models") models = value;
    else if (flag == "--start") start_from = value;
    else if (flag == "--asm-reference-size") asm_options.reference_size = std::stod(value);
    else if (flag == "--asm-levels") asm_options.levels = std::stoi(value);
    else if (flag == "--asm-profile") asm_options.profile_half_length = std::stoi(value);
    else if (flag == "--asm-search") asm_fit.search_half_length = std::stoi(value);
    else if (flag == "--asm-iterations") asm_fit.max_iterations = std::stoi(value);
    else if (flag == "--asm-temperature") asm_fit.offset_temperature = std::stod(value);
    else if (flag == "--regression-stages") asm_options.regression.stages = std::stoi(value);
    else if (flag == "--mirror") mirror = value == "1";
    else {
      std::cerr << "unknown option " << flag << "\n";
      return 2;
    }
  }
  std::vector<hemiface::bench::Faces68Face> faces;
  if (!hemiface::bench::LoadFaces68Split(dir, &faces, max_train, max_test)) return 77;
  const hemiface::bench::Faces68Sets sets = hemiface::bench::SplitSets(faces, mirror);
  const std::vector<cv::Mat>& train_images = sets.train_images;
  const std::vector<cv::Mat>& test_images = sets.test_images;
  const std::vector<Points>& train_shapes = sets.train_shapes;
  const std::vector<Points>& test_shapes = sets.test_shapes;
  const size_t photos = sets.photos;
  const hemiface::LandmarkScheme scheme = hemiface::LandmarkScheme::IBug68();
  std::printf("machine: %s, %u threads\n", CpuModel().c_str(), std::thread::hardware_concurrency());
  std::printf("faces68: %zu training photos%s, %zu held-out faces (index %% 5 == 4)\n", photos,
              mirror ? " and their mirrors" : "", test_images.size());

  hemiface::FaceDetector detector{hemiface::FaceDetectorOptions()};
  auto start = Clock::now();
  std::vector<std::optional<hemiface::FaceBox>> detections;
  const hemiface::FaceBoxRelation relation = hemiface::MeasureFaceBoxRelation(&detector, train_images, train_shapes, &detections);
  const double relation_seconds = Seconds(Clock::now() - start);
  std::printf("box relation on %d faces (%.1f s): dx %.3f dy %.3f side %.3f\n", relation.faces, relation_seconds, relation.dx,
              relation.dy, relation.side);
  auto wanted = [&](const std::string& name) { return ("," + models + ",").find("," + name + ",") != std::string::npos; };
  // Every model's shape model is this one (same shapes, same options): the starts use its mean.
  const hemiface::ShapeModel shape_model = hemiface::ShapeModel::Train(train_shapes, scheme, options.shape);
  // Detector boxes for the held-out faces: the one overlapping the truth's expected box.
  std::vector<int> detected;
  std::vector<hemiface::FaceBox> boxes_used;
  std::vector<Points> starts;
  int missed = 0;
  for (size_t i = 0; i < test_images.size(); ++i) {
    const std::vector<hemiface::FaceBox> boxes = detector.DetectAll(test_images[i]);
    const hemiface::FaceBox* best = hemiface::BestOverlap(boxes, relation.Apply(test_shapes[i]), 0.3);
    if (!best) {
      ++missed;
      continue;
    }
    detected.push_back(static_cast<int>(i));
    boxes_used.push_back(*best);
    starts.push_back(start_from == "truth" ? test_shapes[i] : relation.Place(*best, shape_model.mean()));
  }
  if (start_from == "dlib") {
    const auto tracker = hemiface::CreateDlibTracker(hemiface::DlibTrackerOptions());
    int from_box = 0;
    for (size_t k = 0; k < detected.size(); ++k) {
      hemiface::Frame frame;
      frame.image = test_images[static_cast<size_t>(detected[k])];
      frame.starts_sequence = true;
      const hemiface::TrackResult r = tracker->Track(frame);
      if (r.success) starts[k] = r.landmarks.points;
      else ++from_box;
    }
    std::printf("start: the pretrained dlib tracker's landmarks (from the box on %d faces dlib did not find)\n", from_box);
  }
  std::printf("detector missed %d of %zu held-out faces; they are not scored\n", missed, test_images.size());

  // Our fits of every detected face, by fitter (the baseline: the start itself).
  std::vector<std::pair<std::string, std::vector<Points>>> results = {{start_from == "dlib" ? "the start (dlib)" : "detector box only", starts}};
  std::vector<double> seconds = {0};
  auto fit_all = [&](const std::string& name, const std::function<Points(const cv::Mat&, const Points&)>& fit) {
    std::vector<Points> fitted(detected.size());
    start = Clock::now();
    for (size_t k = 0; k < detected.size(); ++k) fitted[k] = fit(test_images[static_cast<size_t>(detected[k])], starts[k]);
    seconds.push_back(Seconds(Clock::now() - start));
    results.emplace_back(name, std::move(fitted));
  };
  if (wanted("aam")) {
    start = Clock::now();
    const hemiface::AamModel model = hemiface::AamModel::Train(train_images, train_shapes, scheme, relation, options);
    std::printf("AAM trained in %.1f s: %d shape modes", Seconds(Clock::now() - start), model.shape_model().num_modes());
    for (const hemiface::AamLevel& level : model.levels())
      std::printf("; level %.0f px: %d pixels, %d texture modes, %d combined", level.scale, level.num_pixels(),
                  static_cast<int>(level.texture_modes.cols()), static_cast<int>(level.combined_modes.cols()));
    std::printf("\n");
    for (const char* name : hemiface::kAamFitterNames) {
      if (std::string(name) == "regression" && !model.has_regression()) continue;
      const auto fitter = hemiface::CreateAamFitter(name, model);
      fit_all(std::string("aam ") + name, [&](const cv::Mat& image, const Points& s) { return fitter->Fit(image, s).shape; });
    }
  }
  // The ASM's fits above its tracker's loss limit (profile distance > 4 x the model's
  // distance_reference(), AsmTrackerOptions::max_distance): the share a tracker would count as lost.
  auto asm_fit_all = [&](const std::string& name, const hemiface::AsmModel& model) {
    int above = 0, update_above = 0;
    std::vector<double> ratios, update_ratios;
    const double factor = hemiface::AsmTrackerOptions().max_distance, limit = factor * model.distance_reference();
    fit_all(name, [&](const cv::Mat& image, const Points& s) {
      const hemiface::AsmFitResult fit = hemiface::FitAsm(model, image, s, asm_fit);
      above += !(fit.distance <= limit);
      ratios.push_back(fit.distance / model.distance_reference());
      if (const hemiface::RegressionSearch* r = model.regression()) {
        update_above += !(fit.last_update <= factor * r->last_update_p95());
        update_ratios.push_back(fit.last_update / r->last_update_p95());
      }
      return fit.shape;
    });
    std::sort(ratios.begin(), ratios.end());
    std::printf("%s: %d of %zu fits above the tracker's loss limit (profile distance %.1f = %g x the model's distance_reference; "
                "the fits' distance / reference: median %.2f, p95 %.2f)\n",
                name.c_str(), above, detected.size(), limit, factor, ratios[ratios.size() / 2], ratios[ratios.size() * 95 / 100]);
    // Loss detection: the same fits started one box side to the right of the face (mostly
    // background, as a tracker that lost the face would start): the share each rule rejects.
    int off_rejected = 0, off_update_rejected = 0;
    for (size_t k = 0; k < detected.size(); ++k) {
      hemiface::FaceBox off = boxes_used[k];
      off.cx += off.side;
      const hemiface::AsmFitResult fit =
          hemiface::FitAsm(model, test_images[static_cast<size_t>(detected[k])], relation.Place(off, shape_model.mean()), asm_fit);
      off_rejected += !(fit.distance <= limit);
      if (model.regression()) off_update_rejected += !(fit.last_update <= factor * model.regression()->last_update_p95());
    }
    std::printf("%s: started one box side off the face, the profile rule rejects %d of %zu fits%s\n", name.c_str(), off_rejected,
                detected.size(),
                model.regression() ? (", the last-update rule " + std::to_string(off_update_rejected)).c_str() : "");
    if (!update_ratios.empty()) {
      std::sort(update_ratios.begin(), update_ratios.end());
      std::printf("%s: %d fits whose last update passes %g x its training p95 (%.2f px; the fits' update / p95: median %.2f, "
                  "p95 %.2f)\n",
                  name.c_str(), update_above, factor, model.regression()->last_update_p95(), update_ratios[update_ratios.size() / 2],
                  update_ratios[update_ratios.size() * 95 / 100]);
    }
  };
  if (wanted("asm")) {
    start = Clock::now();
    const hemiface::AsmModel model = hemiface::AsmModel::Train(train_images, train_shapes, scheme, relation, asm_options);
    std::printf("ASM trained in %.1f s: %d shape modes, %d levels from %.0f px, profiles of %d, search +-%d\n",
                Seconds(Clock::now() - start), model.shape_model().num_modes(), static_cast<int>(model.levels().size()),
                asm_options.reference_size, model.profile_length(), asm_fit.search_half_length);
    asm_fit_all("asm", model);
  }
  if (wanted("asm-regression")) {
    hemiface::AsmTrainingOptions o = asm_options;
    o.fitter = "regression";
    start = Clock::now();
    const hemiface::AsmModel model = hemiface::AsmModel::Train(train_images, train_shapes, scheme, relation, o, detections);
    std::printf("ASM with the learnt search trained in %.1f s: %d stages on %d starts\n", Seconds(Clock::now() - start),
                model.regression()->num_stages(), model.regression()->num_training_samples());
    asm_fit_all("asm regression", model);
  }
  if (wanted("dlib")) {
    const auto tracker = hemiface::CreateDlibTracker(hemiface::DlibTrackerOptions());
    int dlib_missed = 0;
    fit_all("dlib (pretrained)", [&](const cv::Mat& image, const Points& s) {
      hemiface::Frame frame;
      frame.image = image;
      frame.starts_sequence = true;
      const hemiface::TrackResult r = tracker->Track(frame);
      if (r.success) return Points(r.landmarks.points);
      ++dlib_missed;
      return s;
    });
    std::printf("dlib found no face in %d of the detected faces (scored at their start)\n", dlib_missed);
  }
  auto score = [&](size_t faces) {
    for (size_t r = 0; r < results.size(); ++r) {
      Scores scores;
      scores.seconds = seconds[r] * static_cast<double>(faces) / static_cast<double>(std::max<size_t>(1, detected.size()));
      for (size_t k = 0; k < faces; ++k)
        scores.nme.push_back(Nme(results[r].second[k], test_shapes[static_cast<size_t>(detected[k])]));
      scores.Print(results[r].first);
    }
  };
  std::printf("-- all %zu detected held-out faces\n", detected.size());
  score(detected.size());
  std::fflush(stdout);

  const size_t peer_count = std::min<size_t>(detected.size(), static_cast<size_t>(std::max(0, peer_faces)));
  if (peer_count == 0) return 0;
  std::vector<cv::Mat> peer_images;
  std::vector<cv::Rect> peer_boxes;
  for (size_t k = 0; k < peer_count; ++k) {
    peer_images.push_back(test_images[static_cast<size_t>(detected[k])]);
    const hemiface::FaceBox& b = boxes_used[k];
    peer_boxes.emplace_back(static_cast<int>(std::lround(b.cx - b.side / 2)), static_cast<int>(std::lround(b.cy - b.side / 2)),
                            static_cast<int>(std::lround(b.side)), static_cast<int>(std::lround(b.side)));
  }
  std::printf("-- the first %zu detected faces (the peer's)\n", peer_count);
  score(peer_count);
  std::fflush(stdout);
  hemiface::bench::FacemarkAamPeerOptions peer_options;
  peer_options.box_relation = {relation.dx, relation.dy, relation.side};
  const hemiface::bench::FacemarkAamPeerResult peer =
      hemiface::bench::RunFacemarkAamPeer(train_images, train_shapes, peer_images, peer_boxes, peer_options);
  std::printf("OpenCV FacemarkAAM trained in %.1f s on the same %zu images\n", peer.train_seconds, train_images.size());
  Scores peer_scores;
  int peer_failed = 0;
  for (size_t k = 0; k < peer_count; ++k) {
    if (!peer.ok[k]) {
      ++peer_failed;
      continue;
    }
    peer_scores.nme.push_back(Nme(peer.fitted[k], test_shapes[static_cast<size_t>(detected[k])]));
  }
  peer_scores.seconds = peer.fit_seconds_per_face * static_cast<double>(peer_scores.nme.size());
  peer_scores.Print("opencv FacemarkAAM");
  std::printf("FacemarkAAM fits that failed (not scored): %d; notes: %s\n", peer_failed, peer.notes.c_str());
  return 0;
}
