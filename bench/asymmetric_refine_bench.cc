// hemiface_asymmetric_refine_bench [--faces DIR] [--train N] [--deform K] [--min-weight W] [--max-weight W]
//     [--max-shapes M] [--shapes all|no-phantom3d] [--stages S] [--lambda L] [--canvas-scale C] [--cell PX]
//     [--jitter J] [--seed S] [--phantoms N] [--chimeric 0|1] [--model PATH]
//
// Issue 18, a refinement stage after the pretrained dlib predictor: a supervised-descent
// cascade (backends/asm/regression_search.h) trained to move dlib's landmarks to the truth on
// faces that dlib pulls toward symmetry. Training faces: the training part of
// ../shared/data/faces68/train (every 5th image held out, and the six photos of the phantom
// validation), each photo, its mirror, and --deform K one-sided deformations of each: the 3-D
// model's one-sided blendshapes (1..M of one side at weights uniform in [min, max]) moved into
// the photo by the affine camera that best maps the model's mean shape onto its annotations,
// the image warped piecewise-affinely to match (as `phantom` warps) and the landmarks moved
// with it. The cascade starts from the pretrained dlib tracker's landmarks on each training
// image (and --jitter more starts per image near them).
// Measured: held-out faces68 NME of dlib and of dlib + refinement (each photo as a still); and
// on 2-D phantoms (the default script) of Grace Hopper and of --phantoms (default 5) of the six phantom photos kept out of training
// (their annotations as the neutral face), Pearson and least-squares slope of procrustes_asym
// (image plane, all 68 points) on the injected asymmetry, for dlib, dlib + refinement and the
// truth. The 2-D phantom's expressions are its own displacement model (phantom_2d.h), not the 3-D
// model's blendshapes. With --chimeric 1 every dlib tracker of the bench reads the face's
// halves from its chimeras (DlibTrackerOptions::chimeric), so "dlib" is that tracker
// throughout. With --model PATH they use that dlib model instead of the pretrained one (the
// Grace Hopper phantom's neutral face stays the pretrained model's points). Prints numbers,
// asserts nothing.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "backends/asm/regression_search.h"
#include "backends/common/shape_model.h"
#include "backends/dlib/dlib_tracker.h"
#include "bench/faces68_split.h"
#include "bench/machine.h"
#include "framework/geometry/piecewise_affine.h"
#include "framework/geometry/procrustes.h"
#include "framework/phantom/phantom_2d.h"
#include "framework/pose/face_model_3d.h"
#include "framework/stats/descriptive.h"
#include "framework/training/asymmetric_augment.h"
#include "measures/procrustes_asymmetry.h"

namespace {

using hemiface::Points;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string faces = "../shared/data/faces68/train";
  int train = 100000, deform = 4, max_shapes = 3, stages = 2, jitter = 1, phantoms = 5;
  double min_weight = 0.2, max_weight = 1.0, lambda = 50, canvas_scale = 50;
  int cell = 8;
  unsigned seed = 1;
  std::string shapes = "all";
  bool local = false;
  int pull = 0;           // starts per deformation at the truth less a share (uniform 0.3..1) of the deformation
  bool chimeric = false;  // the dlib trackers read each half from its chimera
  std::string model;      // --model: the dlib trackers' model (empty: the pretrained one)
  bool keep_jaw = false;  // the refinement leaves dlib's jaw points (0-16) as they are
};

const char* const kPhantomPhotos[] = {"helen_107288942_1", "helen_1422700214_1", "helen_212409770_1",
                                      "lfpw_image_0017",   "lfpw_image_0327",    "lfpw_image_0568"};
bool IsPhantomPhoto(const std::string& name) {
  for (const char* p : kPhantomPhotos)
    if (name == p) return true;
  return false;
}

// The one-sided expressions of the model, by side (+1 left, -1 right).
std::vector<int> SideShapes(const hemiface::FaceModel3d& model, int side, bool no_phantom3d) {
  const std::vector<std::string> phantom3d = {"mouthSmile", "browInnerUp", "browOuterUp", "eyeBlink", "mouthStretch"};
  std::vector<int> out;
  for (size_t k = 0; k < model.expression_names.size(); ++k) {
    const std::string& name = model.expression_names[k];
    if (hemiface::BlendshapeSide(name) != side) continue;
    if (no_phantom3d) {
      bool skip = false;
      for (const std::string& p : phantom3d) skip = skip || name.rfind(p, 0) == 0;
      if (skip) continue;
    }
    out.push_back(static_cast<int>(k));
  }
  return out;
}

double SignedArea(const Points& p, const hemiface::Triangle& t) {
  const Eigen::RowVector2d a = p.row(t[1]) - p.row(t[0]), b = p.row(t[2]) - p.row(t[0]);
  return a.x() * b.y() - a.y() * b.x();
}

Points WithBorder(const Points& landmarks, const cv::Size& size) {
  Points all(landmarks.rows() + 8, 2);
  all.topRows(landmarks.rows()) = landmarks;
  const double w = size.width - 1, h = size.height - 1;
  const double border[8][2] = {{0, 0}, {w / 2, 0}, {w, 0}, {w, h / 2}, {w, h}, {w / 2, h}, {0, h}, {0, h / 2}};
  for (int k = 0; k < 8; ++k) all.row(landmarks.rows() + k) << border[k][0], border[k][1];
  return all;
}

// One one-sided deformation of a photo (see the header), or false when it would fold the warp
// or leave the image.
bool Deform(const cv::Mat& image, const Points& landmarks, const hemiface::FaceModel3d& model, const Options& o,
            const std::vector<int> by_side[2], std::mt19937* rng, cv::Mat* out_image, Points* out_shape) {
  const int n = model.num_points;
  // The affine camera: landmarks ~ [X 1] B, B 4 x 2.
  Eigen::MatrixXd x(n, 4);
  for (int i = 0; i < n; ++i) x.row(i) << model.mean(3 * i), model.mean(3 * i + 1), model.mean(3 * i + 2), 1;
  const Eigen::MatrixXd b = x.colPivHouseholderQr().solve(landmarks);
  const std::vector<int>& shapes = by_side[std::uniform_int_distribution<int>(0, 1)(*rng)];
  std::vector<int> pick = shapes;
  std::shuffle(pick.begin(), pick.end(), *rng);
  const int count = std::uniform_int_distribution<int>(1, std::min<int>(o.max_shapes, static_cast<int>(pick.size())))(*rng);
  std::uniform_real_distribution<double> weight(o.min_weight, o.max_weight);
  Eigen::VectorXd d3 = Eigen::VectorXd::Zero(3 * n);
  for (int k = 0; k < count; ++k) d3 += weight(*rng) * model.expression.col(pick[static_cast<size_t>(k)]);
  Points moved = landmarks;
  for (int i = 0; i < n; ++i) moved.row(i) += Eigen::RowVector3d(d3(3 * i), d3(3 * i + 1), d3(3 * i + 2)) * b.topRows(3);
  for (int i = 0; i < n; ++i)
    if (moved(i, 0) < 1 || moved(i, 1) < 1 || moved(i, 0) > image.cols - 2 || moved(i, 1) > image.rows - 2) return false;
  const Points source = WithBorder(landmarks, image.size()), target = WithBorder(moved, image.size());
  const std::vector<hemiface::Triangle> triangles = hemiface::DelaunayTriangles(source);
  for (const hemiface::Triangle& t : triangles) {
    const double a = SignedArea(source, t), c = SignedArea(target, t);
    if (a * c <= 0 || std::abs(c) < 1e-6) return false;
  }
  *out_image = hemiface::PiecewiseAffineWarp(target, triangles, image.size()).Warp(image, source);
  *out_shape = moved;
  return true;
}

// The dlib tracker with options `dlib` on each image as a still, on two threads; false where it
// found no face.
std::vector<std::optional<Points>> DlibStills(const std::vector<cv::Mat>& images, const hemiface::DlibTrackerOptions& dlib) {
  std::vector<std::optional<Points>> out(images.size());
  auto work = [&](size_t first) {
    const auto tracker = hemiface::CreateDlibTracker(dlib);
    for (size_t i = first; i < images.size(); i += 2) {
      hemiface::Frame frame;
      frame.image = images[i];
      frame.starts_sequence = true;
      const hemiface::TrackResult r = tracker->Track(frame);
      if (r.success) out[i] = r.landmarks.points;
    }
  };
  std::thread t(work, 1);
  work(0);
  t.join();
  return out;
}

struct Fit {
  double pearson = 0, slope = 0;
};
Fit PearsonSlope(const std::vector<double>& x, const std::vector<double>& y) {
  return {hemiface::PearsonCorrelation(x, y), hemiface::LeastSquaresSlope(x, y)};
}

int Run(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--faces") o.faces = v;
    else if (k == "--train") o.train = std::stoi(v);
    else if (k == "--deform") o.deform = std::stoi(v);
    else if (k == "--min-weight") o.min_weight = std::stod(v);
    else if (k == "--max-weight") o.max_weight = std::stod(v);
    else if (k == "--max-shapes") o.max_shapes = std::stoi(v);
    else if (k == "--shapes") o.shapes = v;
    else if (k == "--stages") o.stages = std::stoi(v);
    else if (k == "--lambda") o.lambda = std::stod(v);
    else if (k == "--canvas-scale") o.canvas_scale = std::stod(v);
    else if (k == "--cell") o.cell = std::stoi(v);
    else if (k == "--jitter") o.jitter = std::stoi(v);
    else if (k == "--seed") o.seed = static_cast<unsigned>(std::stoul(v));
    else if (k == "--phantoms") o.phantoms = std::stoi(v);
    else if (k == "--local") o.local = std::stoi(v) != 0;
    else if (k == "--pull") o.pull = std::stoi(v);
    else if (k == "--keep-jaw") o.keep_jaw = std::stoi(v) != 0;
    else if (k == "--chimeric") o.chimeric = std::stoi(v) != 0;
    else if (k == "--model") o.model = v;
    else {
      std::cerr << "unknown option " << k << "\n";
      return 2;
    }
  }
  std::printf("machine: %s, %u threads\n", hemiface::bench::CpuModel().c_str(), std::thread::hardware_concurrency());
  hemiface::DlibTrackerOptions dlib;
  dlib.chimeric = o.chimeric;
  if (!o.model.empty()) dlib.model_path = o.model;
  std::printf("dlib tracker: %s%s\n", o.model.empty() ? "pretrained model" : o.model.c_str(),
              o.chimeric ? ", each half read from its chimera (--chimeric 1)" : "");
  std::vector<hemiface::bench::Faces68Face> faces;
  if (!hemiface::bench::LoadFaces68Split(o.faces, &faces)) return 0;
  const hemiface::FaceModel3d& model = hemiface::BuiltinFaceModel3d();
  const hemiface::LandmarkScheme scheme = hemiface::LandmarkScheme::IBug68();
  const bool no_phantom3d = o.shapes == "no-phantom3d";
  const std::vector<int> by_side[2] = {SideShapes(model, 1, no_phantom3d), SideShapes(model, -1, no_phantom3d)};
  std::printf("one-sided shapes: %zu left, %zu right (%s); %d per deformation at most, weights %.2f..%.2f\n",
              by_side[0].size(), by_side[1].size(), o.shapes.c_str(), o.max_shapes, o.min_weight, o.max_weight);

  // Training images: photo, mirror, deformations of each.
  auto t0 = Clock::now();
  std::vector<cv::Mat> images;
  std::vector<Points> shapes, undeformed;  // undeformed: the shape before the deformation (empty: none)
  std::vector<const hemiface::bench::Faces68Face*> held_out, phantom_faces;
  int photos = 0, rejected = 0;
  double moved_iod = 0;
  for (const auto& f : faces) {
    if (f.held_out) {
      held_out.push_back(&f);
      continue;
    }
    if (IsPhantomPhoto(f.name)) {
      phantom_faces.push_back(&f);
      continue;
    }
    if (photos >= o.train) continue;
    ++photos;
    const hemiface::AugmentedFace mirror = hemiface::MirroredFace(f.image, f.shape, scheme);
    const cv::Mat* bases[2] = {&f.image, &mirror.image};
    const Points* base_shapes[2] = {&f.shape, &mirror.landmarks};
    for (int b = 0; b < 2; ++b) {
      images.push_back(*bases[b]);
      shapes.push_back(*base_shapes[b]);
      undeformed.emplace_back();
    }
    std::mt19937 rng(o.seed * 100003u + static_cast<unsigned>(photos));
    for (int k = 0; k < o.deform; ++k) {
      cv::Mat img;
      Points s;
      const int b = k % 2;
      if (!Deform(*bases[b], *base_shapes[b], model, o, by_side, &rng, &img, &s)) {
        ++rejected;
        continue;
      }
      const double iod = (base_shapes[b]->row(36) - base_shapes[b]->row(45)).norm();
      moved_iod += (s - *base_shapes[b]).rowwise().norm().maxCoeff() / iod;
      images.push_back(img);
      shapes.push_back(s);
      undeformed.push_back(*base_shapes[b]);
    }
  }
  const int deformations = static_cast<int>(images.size()) - 2 * photos;
  std::printf("training: %d photos, %zu images (%d deformations, %d rejected; largest point movement %.3f IOD on average), %.1f s\n",
              photos, images.size(), deformations, rejected, moved_iod / std::max(1, deformations),
              std::chrono::duration<double>(Clock::now() - t0).count());

  t0 = Clock::now();
  const std::vector<std::optional<Points>> dlib_train = DlibStills(images, dlib);
  std::vector<hemiface::RegressionSearch::Start> starts;
  std::mt19937 jitter_rng(o.seed);
  double start_nme = 0;
  std::uniform_real_distribution<double> share(0.3, 1.0);
  int pulled = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    if (undeformed[i].rows() > 0)
      for (int k = 0; k < o.pull; ++k, ++pulled) starts.push_back({i, shapes[i] - share(jitter_rng) * (shapes[i] - undeformed[i])});
    if (!dlib_train[i]) continue;
    starts.push_back({i, *dlib_train[i]});
    start_nme += hemiface::bench::Nme(*dlib_train[i], shapes[i]);
    for (int k = 0; k < o.jitter; ++k) {
      std::vector<Points> near = hemiface::RegressionSearch::NearStarts(*dlib_train[i], 1, &jitter_rng);
      starts.push_back({i, near[0]});
    }
  }
  const size_t found = (starts.size() - static_cast<size_t>(pulled)) / static_cast<size_t>(1 + o.jitter);
  std::printf("dlib on the training images: %zu of %zu found, mean NME %.4f (%.1f s)\n", found, images.size(),
              start_nme / static_cast<double>(found), std::chrono::duration<double>(Clock::now() - t0).count());

  hemiface::RegressionSearchOptions ro;
  ro.stages = o.stages;
  ro.lambda = o.lambda;
  ro.canvas_scale = o.canvas_scale;
  ro.cell = o.cell;
  ro.local = o.local;
  // The mean shape (centred, unit RMS size, upright), as the ASM's shape model has it.
  const Points mean = hemiface::GeneralisedProcrustes(shapes).mean;
  t0 = Clock::now();
  const hemiface::RegressionSearch refine = hemiface::RegressionSearch::TrainFromStarts(
      images, shapes, starts, mean, ro, [](const std::string& line) { std::printf("  %s\n", line.c_str()); std::fflush(stdout); });
  std::printf("refinement: %d stages, canvas scale %.0f, cell %d, lambda %.0f, %d samples, trained in %.1f s\n", o.stages,
              o.canvas_scale, o.cell, o.lambda, refine.num_training_samples(),
              std::chrono::duration<double>(Clock::now() - t0).count());

  // The refinement of dlib's landmarks `start` on `image`.
  auto refined_of = [&](const cv::Mat& image, const Points& start) {
    Points p = refine.Fit(image, start).shape;
    if (o.keep_jaw) p.topRows(17) = start.topRows(17);
    return p;
  };
  const auto measure_all = hemiface::CreateProcrustesAsymmetry(hemiface::ProcrustesAsymmetryOptions(), scheme);
  const std::vector<std::string> columns = measure_all->ColumnNames();
  const size_t col_all = static_cast<size_t>(std::find(columns.begin(), columns.end(), "procrustes_asym") - columns.begin());
  const size_t col_mouth = static_cast<size_t>(std::find(columns.begin(), columns.end(), "procrustes_asym_mouth") - columns.begin());
  auto asym_of = [&](const cv::Mat& image, const Points& p, size_t column) {
    hemiface::Frame frame;
    frame.image = image;
    hemiface::TrackResult t;
    t.success = true;
    t.landmarks.points = p;
    return measure_all->Compute(frame, t).values[column];
  };

  // Held-out NME.
  {
    std::vector<cv::Mat> test_images;
    for (const auto* f : held_out) test_images.push_back(f->image);
    const std::vector<std::optional<Points>> dlib_test = DlibStills(test_images, dlib);
    std::vector<cv::Mat> flipped_images(test_images.size());
    for (size_t i = 0; i < test_images.size(); ++i) cv::flip(test_images[i], flipped_images[i], 1);
    const std::vector<std::optional<Points>> dlib_flipped = DlibStills(flipped_images, dlib);
    std::vector<double> before_m, after_m;
    // Near-frontal photos (the annotations' nose tip within 0.05 IOD of the outer eye corners'
    // midpoint, along the eye line): asymmetry of annotators, dlib, refined, both mirror-averaged.
    std::vector<double> real[2][5];  // [all, mouth][annotators, dlib, refined, dlib mirror-avg., refined mirror-avg.]
    std::vector<double> before, after;
    double seconds = 0;
    for (size_t i = 0; i < held_out.size(); ++i) {
      if (!dlib_test[i]) continue;
      before.push_back(hemiface::bench::Nme(*dlib_test[i], held_out[i]->shape));
      const auto s = Clock::now();
      const Points r = refined_of(held_out[i]->image, *dlib_test[i]);
      seconds += std::chrono::duration<double>(Clock::now() - s).count();
      after.push_back(hemiface::bench::Nme(r, held_out[i]->shape));
      if (dlib_flipped[i]) {
        const int w = test_images[i].cols;
        const Points back = hemiface::MirroredLandmarks(*dlib_flipped[i], w, scheme);
        before_m.push_back(hemiface::bench::Nme((*dlib_test[i] + back) / 2, held_out[i]->shape));
        const Points refined_m = (r + hemiface::MirroredLandmarks(refined_of(flipped_images[i], *dlib_flipped[i]), w, scheme)) / 2;
        after_m.push_back(hemiface::bench::Nme(refined_m, held_out[i]->shape));
        const Points& a = held_out[i]->shape;
        const Eigen::RowVector2d eye = a.row(45) - a.row(36), mid = (a.row(45) + a.row(36)) / 2;
        if (std::abs((a.row(30) - mid).dot(eye) / eye.squaredNorm()) < 0.05) {
          const Points* ps[5] = {&a, &*dlib_test[i], &r, nullptr, &refined_m};
          const Points dlib_m = (*dlib_test[i] + back) / 2;
          ps[3] = &dlib_m;
          for (int c = 0; c < 2; ++c)
            for (int k = 0; k < 5; ++k) real[c][k].push_back(asym_of(test_images[i], *ps[k], c == 0 ? col_all : col_mouth));
        }
      }
    }
    auto report = [](const char* name, std::vector<double> v) {
      double mean_v = 0;
      int fail = 0;
      for (double x : v) mean_v += x / v.size(), fail += x > 0.08;
      std::sort(v.begin(), v.end());
      std::printf("  %-22s NME mean %.4f, median %.4f, failures %.1f%%\n", name, mean_v, v[v.size() / 2], 100.0 * fail / v.size());
    };
    std::printf("held-out faces68: %zu of %zu found by dlib\n", before.size(), held_out.size());
    report("dlib (pretrained)", before);
    report("dlib + refinement", after);
    report("dlib, mirror-averaged", before_m);
    report("refined, mirror-averaged", after_m);
    std::printf("  refinement: %.2f ms per face\n", 1000 * seconds / before.size());
    std::printf("near-frontal held-out photos (%zu): Pearson, slope of each one's procrustes_asym on the annotators'\n", real[0][0].size());
    const char* names[5] = {"", "dlib", "dlib + refinement", "dlib, mirror-averaged", "refined, mirror-averaged"};
    for (int k = 1; k < 5; ++k) {
      const Fit all = PearsonSlope(real[0][0], real[0][k]), mouth = PearsonSlope(real[1][0], real[1][k]);
      std::printf("  %-26s all points %.3f, %.3f   mouth %.3f, %.3f\n", names[k], all.pearson, all.slope, mouth.pearson, mouth.slope);
    }
  }

  // Phantoms.
  std::vector<std::pair<std::string, std::pair<cv::Mat, Points>>> sources;
  {
    const std::string grace = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
    const cv::Mat photo = cv::imread(grace, cv::IMREAD_COLOR);
    // The phantom's neutral face: the pretrained model's points on the photo, as `hemiface phantom` takes them.
    const auto lm = DlibStills({photo}, hemiface::DlibTrackerOptions());
    if (lm[0]) sources.push_back({"grace_hopper", {photo, *lm[0]}});
    for (size_t k = 0; k < phantom_faces.size() && static_cast<int>(sources.size()) < 1 + o.phantoms; ++k)
      sources.push_back({phantom_faces[k]->name, {phantom_faces[k]->image, phantom_faces[k]->shape}});
  }
  const hemiface::PhantomScript script = hemiface::ParsePhantomScript(hemiface::kDefaultPhantomScript, "default");
  std::printf("2-D phantoms (default script, %lld frames): Pearson, slope (share of the truth's)\n",
              static_cast<long long>(script.FrameCount()));
  std::printf("  %-20s %-22s %-22s %-22s %-22s %s\n", "photo", "dlib", "dlib, mirror-averaged", "dlib + refinement",
              "refined, mirror-avg.", "truth");
  for (const auto& [name, src] : sources) {
    const hemiface::PhantomRenderer renderer(src.first, src.second);
    const auto tracker = hemiface::CreateDlibTracker(dlib);
    const auto mirror_tracker = hemiface::CreateDlibTracker(dlib);
    std::vector<double> dlib_mirror_asym, refined_mirror_asym;
    const auto measure = hemiface::CreateProcrustesAsymmetry(hemiface::ProcrustesAsymmetryOptions(), scheme);
    const std::vector<std::string> names = measure->ColumnNames();
    const size_t column = static_cast<size_t>(std::find(names.begin(), names.end(), "procrustes_asym") - names.begin());
    std::vector<double> injected, dlib_asym, refined_asym, truth_asym;
    std::vector<std::array<double, 4>> by_segment(script.segments.size(), {0, 0, 0, 0});  // truth, dlib, refined, frames
    double corner_moved = 0, corner_dlib = 0, corner_refined = 0;
    int corner_frames = 0;
    auto asym = [&](const hemiface::Frame& frame, const Points& p) {
      hemiface::TrackResult t;
      t.success = true;
      t.landmarks.points = p;
      const hemiface::MeasureResult m = measure->Compute(frame, t);
      return m.values[column];
    };
    for (int64_t k = 0; k < script.FrameCount(); ++k) {
      const hemiface::PhantomState state = hemiface::PhantomStateAt(script, k);
      hemiface::Frame frame;
      frame.index = k;
      frame.image = renderer.Render(state);
      frame.starts_sequence = k == 0;
      const hemiface::TrackResult r = tracker->Track(frame);
      hemiface::Frame flipped = frame;
      flipped.image = cv::Mat();  // not the frame's buffer
      cv::flip(frame.image, flipped.image, 1);
      const hemiface::TrackResult rm = mirror_tracker->Track(flipped);
      if (!r.success || !rm.success) continue;
      const int w = frame.image.cols;
      dlib_mirror_asym.push_back(asym(frame, (r.landmarks.points + hemiface::MirroredLandmarks(rm.landmarks.points, w, scheme)) / 2));
      refined_mirror_asym.push_back(asym(frame, (refined_of(frame.image, r.landmarks.points) +
                                                 hemiface::MirroredLandmarks(refined_of(flipped.image, rm.landmarks.points), w, scheme)) / 2));
      injected.push_back(renderer.InjectedAsymmetry(state));
      dlib_asym.push_back(asym(frame, r.landmarks.points));
      const Points refined = refined_of(frame.image, r.landmarks.points);
      const Points truth = renderer.Landmarks(state);
      refined_asym.push_back(asym(frame, refined));
      truth_asym.push_back(asym(frame, truth));
      auto& seg = by_segment[static_cast<size_t>(state.segment)];
      seg[0] += truth_asym.back(), seg[1] += dlib_asym.back(), seg[2] += refined_asym.back(), seg[3] += 1;
      if (state.expression == hemiface::PhantomExpression::kSmile && state.side != hemiface::PhantomSide::kBoth &&
          std::max(state.amount_left, state.amount_right) > 0.8) {
        const int c = state.amount_left > state.amount_right ? 54 : 48;
        const double iod = (truth.row(36) - truth.row(45)).norm();
        corner_moved += (truth.row(c) - renderer.neutral().row(c)).norm() / iod;
        corner_dlib += (r.landmarks.points.row(c) - truth.row(c)).norm() / iod;
        corner_refined += (refined.row(c) - truth.row(c)).norm() / iod;
        ++corner_frames;
      }
    }
    const Fit d = PearsonSlope(injected, dlib_asym), f = PearsonSlope(injected, refined_asym), t = PearsonSlope(injected, truth_asym);
    const Fit dm = PearsonSlope(injected, dlib_mirror_asym), fm = PearsonSlope(injected, refined_mirror_asym);
    std::printf("  %-20s %.3f %.3f (%3.0f%%)     %.3f %.3f (%3.0f%%)     %.3f %.3f (%3.0f%%)     %.3f %.3f (%3.0f%%)     %.3f %.3f  [%zu frames]\n",
                name.c_str(), d.pearson, d.slope, 100 * d.slope / t.slope, dm.pearson, dm.slope, 100 * dm.slope / t.slope, f.pearson,
                f.slope, 100 * f.slope / t.slope, fm.pearson, fm.slope, 100 * fm.slope / t.slope, t.pearson, t.slope, injected.size());
    if (corner_frames > 0)
      std::printf("  %-20s smiling corner at the smiles' peaks (%d frames): moved %.3f IOD; error dlib %.3f, refined %.3f\n", "",
                  corner_frames, corner_moved / corner_frames, corner_dlib / corner_frames, corner_refined / corner_frames);
    std::printf("  %-20s by segment, mean procrustes_asym truth / dlib / refined:", "");
    for (const auto& seg : by_segment)
      if (seg[3] > 0) std::printf(" %.3f/%.3f/%.3f", seg[0] / seg[3], seg[1] / seg[3], seg[2] / seg[3]);
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
