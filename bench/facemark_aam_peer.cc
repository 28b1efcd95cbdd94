#include "bench/facemark_aam_peer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <opencv2/face.hpp>
#include <opencv2/objdetect.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "framework/util/errors.h"

namespace hemiface::bench {
namespace {

constexpr int kNumPoints = 68;  // FacemarkAAM's output copy hard-codes 68 points per face

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::vector<cv::Point2f> ToCv(const Points& points) {
  std::vector<cv::Point2f> out(static_cast<size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    out[static_cast<size_t>(i)] = cv::Point2f(static_cast<float>(points(i, 0)), static_cast<float>(points(i, 1)));
  return out;
}

Points FromCv(const std::vector<cv::Point2f>& points) {
  Points out(static_cast<Eigen::Index>(points.size()), 2);
  for (size_t i = 0; i < points.size(); ++i) out.row(static_cast<Eigen::Index>(i)) << points[i].x, points[i].y;
  return out;
}

double RmsSize(const Points& points) {
  const Eigen::RowVector2d c = points.colwise().mean();
  return std::sqrt((points.rowwise() - c).rowwise().squaredNorm().mean());
}

cv::face::FacemarkAAM::Config MakeConfig(double scale, double angle, const Eigen::Vector2d& t, int scale_index) {
  cv::Mat r = (cv::Mat_<float>(2, 2) << static_cast<float>(std::cos(angle)), static_cast<float>(-std::sin(angle)),
               static_cast<float>(std::sin(angle)), static_cast<float>(std::cos(angle)));
  return cv::face::FacemarkAAM::Config(r, cv::Point2f(static_cast<float>(t.x()), static_cast<float>(t.y())),
                                       static_cast<float>(scale), scale_index);
}

// Upright mean shape where the box relation says the landmarks are. The box centre follows
// dlib's convention (0.5 * (left + right) with right = left + width - 1) so the relation
// measured on dlib rectangles carries over unchanged.
cv::face::FacemarkAAM::Config BoxConfig(const cv::Rect& box, const Points& s0, const FacemarkAamBoxRelation& relation,
                                        int scale_index) {
  const double side = 0.5 * (box.width + box.height);
  const double size = side / relation.side;
  const Eigen::Vector2d centre(box.x + 0.5 * (box.width - 1) - relation.dx * size,
                               box.y + 0.5 * (box.height - 1) - relation.dy * size);
  const double scale = size / RmsSize(s0);
  const Eigen::Vector2d s0_centre = s0.colwise().mean().transpose();
  return MakeConfig(scale, 0.0, centre - scale * s0_centre, scale_index);
}

// The similarity that maps s0 onto `shape` in the least-squares sense: how a finer stage
// inherits the pose a coarser one found.
cv::face::FacemarkAAM::Config SimilarityConfig(const Points& s0, const Points& shape, int scale_index) {
  const Eigen::RowVector2d ms = s0.colwise().mean(), mt = shape.colwise().mean();
  const Points x = s0.rowwise() - ms, y = shape.rowwise() - mt;
  const double xx = x.squaredNorm();
  const double a = (x.col(0).dot(y.col(0)) + x.col(1).dot(y.col(1))) / xx;
  const double b = (x.col(0).dot(y.col(1)) - x.col(1).dot(y.col(0))) / xx;
  const double scale = std::hypot(a, b), angle = std::atan2(b, a);
  const Eigen::Matrix2d sr = (Eigen::Matrix2d() << a, -b, b, a).finished();
  return MakeConfig(scale, angle, mt.transpose() - sr * ms.transpose(), scale_index);
}

// OpenCV sample's getInitialFitting(): a Haar eye cascade inside the box, and if it finds
// exactly two eyes, scale, rotation and translation that put the mean shape's eye centres
// ((36+39)/2 and (42+45)/2) on the detections' centres, the image-left eye as the pivot.
// Same parameters as the sample (scale factor 1.1, 2 neighbours, minimum 20x20); the box is
// clipped to the image because the sample's image(face) would throw outside it. One addition:
// a pair whose scale is off the box's (in `config` on entry) by more than 2x is refused, as
// two detections of one eye give a scale near 0 and FacemarkAAM then throws in resize().
bool EyeConfig(const cv::Mat& image, const cv::Rect& box, const Points& s0, cv::CascadeClassifier& cascade,
               int scale_index, cv::face::FacemarkAAM::Config* config) {
  const cv::Rect roi = box & cv::Rect(0, 0, image.cols, image.rows);
  if (roi.width <= 0 || roi.height <= 0) return false;
  std::vector<cv::Rect> eyes;
  cascade.detectMultiScale(image(roi), eyes, 1.1, 2, cv::CASCADE_SCALE_IMAGE, cv::Size(20, 20));
  if (eyes.size() != 2) return false;
  Eigen::Vector2d c[2];
  for (int j = 0; j < 2; ++j)
    c[j] = Eigen::Vector2d(roi.x + eyes[j].x + 0.5 * eyes[j].width, roi.y + eyes[j].y + 0.5 * eyes[j].height);
  if (c[1].x() < c[0].x()) std::swap(c[0], c[1]);
  const Eigen::Vector2d e1 = 0.5 * (s0.row(36) + s0.row(39)).transpose();
  const Eigen::Vector2d e2 = 0.5 * (s0.row(42) + s0.row(45)).transpose();
  const double model_distance = (e2 - e1).norm();
  if (model_distance <= 0) return false;
  const double scale = (c[1] - c[0]).norm() / model_distance;
  if (!(scale > 0.5 * config->scale && scale < 2.0 * config->scale)) return false;
  const double angle =
      std::atan2(c[1].y() - c[0].y(), c[1].x() - c[0].x()) - std::atan2(e2.y() - e1.y(), e2.x() - e1.x());
  const Eigen::Matrix2d r =
      (Eigen::Matrix2d() << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle)).finished();
  *config = MakeConfig(scale, angle, c[0] - scale * r * e1, scale_index);
  return true;
}

void CheckImage(const cv::Mat& image, const std::string& what) {
  if (image.empty() || image.type() != CV_8UC3)
    throw Error(ErrorKind::kData, what + " is " + (image.empty() ? "empty" : "not BGR CV_8UC3"));
}

std::string Join(const std::vector<float>& values) {
  std::ostringstream out;
  for (size_t i = 0; i < values.size(); ++i) out << (i ? "," : "") << values[i];
  return out.str();
}

}  // namespace

FacemarkAamPeerResult RunFacemarkAamPeer(const std::vector<cv::Mat>& train_images,
                                         const std::vector<Points>& train_points,
                                         const std::vector<cv::Mat>& test_images,
                                         const std::vector<cv::Rect>& test_boxes,
                                         const FacemarkAamPeerOptions& options) {
  if (train_images.size() != train_points.size())
    throw Error(ErrorKind::kUsage, "FacemarkAAM peer: " + std::to_string(train_images.size()) +
                                       " training images but " + std::to_string(train_points.size()) + " shapes");
  if (test_images.size() != test_boxes.size())
    throw Error(ErrorKind::kUsage, "FacemarkAAM peer: " + std::to_string(test_images.size()) + " test images but " +
                                       std::to_string(test_boxes.size()) + " boxes");
  if (train_images.empty()) throw Error(ErrorKind::kUsage, "FacemarkAAM peer: no training images");
  if (options.scales.empty() ||
      std::any_of(options.scales.begin(), options.scales.end(), [](float s) { return !(s > 0 && std::isfinite(s)); }))
    throw Error(ErrorKind::kUsage, "FacemarkAAM peer: scales must be a non-empty list of positive numbers");
  const int num_scales = static_cast<int>(options.scales.size());
  const int fit_index = options.fit_scale_index < 0 ? num_scales - 1 : options.fit_scale_index;
  if (fit_index >= num_scales)
    throw Error(ErrorKind::kUsage, "FacemarkAAM peer: fit_scale_index " + std::to_string(options.fit_scale_index) +
                                       " but only " + std::to_string(num_scales) + " scales");
  if (options.max_n < 0 || options.max_m < 0 || options.n < 0 || options.m < 0 || options.n_iter < 0 ||
      !(options.box_relation.side > 0))
    throw Error(ErrorKind::kUsage, "FacemarkAAM peer: negative parameter or non-positive box_relation.side");

  std::vector<std::vector<cv::Point2f>> train_cv(train_points.size());
  for (size_t i = 0; i < train_images.size(); ++i) {
    CheckImage(train_images[i], "training image " + std::to_string(i));
    if (train_points[i].rows() != kNumPoints || !train_points[i].allFinite())
      throw Error(ErrorKind::kData,
                  "training shape " + std::to_string(i) + " is not " + std::to_string(kNumPoints) + " finite points");
    train_cv[i] = ToCv(train_points[i]);
  }

  cv::face::FacemarkAAM::Params params;
  params.verbose = false;  // OpenCV printf()s a line per training image otherwise
  params.scales = options.scales;
  if (options.max_n > 0) params.max_n = options.max_n;
  if (options.max_m > 0) params.max_m = options.max_m;
  if (options.n > 0) params.n = options.n;
  if (options.m > 0) params.m = options.m;
  if (options.n_iter > 0) params.n_iter = options.n_iter;
  params.save_model = !options.work_dir.empty();
  if (params.save_model) {
    std::error_code ec;
    std::filesystem::create_directories(options.work_dir, ec);
    if (ec)
      throw Error(ErrorKind::kOutput, "cannot create FacemarkAAM work dir '" + options.work_dir + "': " + ec.message());
    params.model_filename = (std::filesystem::path(options.work_dir) / "facemark_aam.yaml").string();
  }

  cv::CascadeClassifier eye_cascade;
  if (!options.eye_cascade_path.empty() && !eye_cascade.load(options.eye_cascade_path))
    throw Error(ErrorKind::kModel, "cannot load eye cascade '" + options.eye_cascade_path + "'");

  FacemarkAamPeerResult result;
  cv::Ptr<cv::face::FacemarkAAM> aam = cv::face::FacemarkAAM::create(params);
  const Clock::time_point train_start = Clock::now();
  try {
    // addTrainingSample() keeps only a header of each image (no copy) until training() ends,
    // which train_images outlives. It casts the landmarks to std::vector<Point2f>, hence train_cv.
    for (size_t i = 0; i < train_images.size(); ++i) aam->addTrainingSample(train_images[i], train_cv[i]);
    aam->training();
  } catch (const cv::Exception& e) {
    throw Error(ErrorKind::kData, std::string("FacemarkAAM training failed: ") + e.what());
  }
  result.train_seconds = SecondsSince(train_start);

  cv::face::FacemarkAAM::Data data;
  aam->getData(&data);
  const Points s0 = FromCv(data.s0);  // zero-mean, upright, about the training faces' size

  result.fitted.assign(test_images.size(), Points());
  result.ok.assign(test_images.size(), false);
  double fit_seconds = 0, init_seconds = 0;
  int eyes_found = 0, failures = 0;
  std::vector<std::string> failure_notes;
  for (size_t i = 0; i < test_images.size(); ++i) {
    const cv::Mat& image = test_images[i];
    if (image.empty() || image.type() != CV_8UC3 || test_boxes[i].width <= 0 || test_boxes[i].height <= 0) {
      ++failures;
      failure_notes.push_back("test " + std::to_string(i) + ": image empty or not BGR, or empty box");
      continue;
    }
    const int first_stage = options.coarse_to_fine ? num_scales - 1 : fit_index;
    const Clock::time_point init_start = Clock::now();
    cv::face::FacemarkAAM::Config config = BoxConfig(test_boxes[i], s0, options.box_relation, first_stage);
    if (!options.eye_cascade_path.empty() && EyeConfig(image, test_boxes[i], s0, eye_cascade, first_stage, &config))
      ++eyes_found;
    init_seconds += SecondsSince(init_start);

    const std::vector<cv::Rect> faces = {test_boxes[i]};  // only counted: fitConfig works from config alone
    Points fitted;
    try {
      for (int stage = first_stage; stage >= fit_index; --stage) {
        if (stage != first_stage) config = SimilarityConfig(s0, fitted, stage);
        std::vector<std::vector<cv::Point2f>> landmarks;
        const Clock::time_point fit_start = Clock::now();
        aam->fitConfig(image, faces, landmarks, {config});
        fit_seconds += SecondsSince(fit_start);
        if (landmarks.size() != 1 || landmarks[0].size() != static_cast<size_t>(kNumPoints))
          throw cv::Exception(cv::Error::StsError, "fitConfig returned no 68-point shape", __func__, __FILE__,
                              __LINE__);
        fitted = FromCv(landmarks[0]);
        if (!fitted.allFinite())
          throw cv::Exception(cv::Error::StsError, "fitConfig returned non-finite points", __func__, __FILE__,
                              __LINE__);
      }
    } catch (const std::exception& e) {  // cv::Exception mostly; FacemarkAAM can also throw bad_alloc
      ++failures;
      failure_notes.push_back("test " + std::to_string(i) + ": " + e.what());
      continue;
    }
    result.fitted[i] = std::move(fitted);
    result.ok[i] = true;
  }
  if (!test_images.empty()) result.fit_seconds_per_face = fit_seconds / static_cast<double>(test_images.size());

  std::ostringstream notes;
  notes << "cv::face::FacemarkAAM (OpenCV " << CV_VERSION << "), " << train_images.size()
        << " training images; Params: scales={" << Join(params.scales) << "} max_n=" << params.max_n
        << " max_m=" << params.max_m << " n=" << params.n << " m=" << params.m << " n_iter=" << params.n_iter
        << " (OpenCV defaults unless set), save_model="
        << (params.save_model ? params.model_filename : std::string("no")) << ". Mean shape s0: RMS size "
        << RmsSize(s0) << " px, so the scale-1 texture frame is about the training faces' size. Fit with scale index "
        << fit_index << (options.coarse_to_fine ? " after coarse-to-fine stages from the last scale" : "")
        << ", one fitConfig() call per face (per stage), " << cv::getNumThreads() << " OpenCV threads. Init: ";
  if (options.eye_cascade_path.empty())
    notes << "box relation only";
  else
    notes << "OpenCV sample's eye-cascade getInitialFitting() (" << options.eye_cascade_path
          << "), a plausible pair of eyes found on " << eyes_found << "/" << test_images.size()
          << " faces, the rest from the box relation";
  notes << " (dx=" << options.box_relation.dx << " dy=" << options.box_relation.dy
        << " side=" << options.box_relation.side << " RMS sizes, upright); initialisation took "
        << (test_images.empty() ? 0.0 : 1e3 * init_seconds / test_images.size())
        << " ms/face, not in fit time. Fit time includes the warp Jacobian FacemarkAAM rebuilds on every call; it runs "
        << "all n_iter iterations and reports success whatever the result, so only exceptions and non-finite points "
        << "count as failures here. " << failures << " of " << test_images.size() << " test faces failed";
  for (size_t k = 0; k < failure_notes.size() && k < 5; ++k) notes << (k ? "; " : ": ") << failure_notes[k];
  if (failure_notes.size() > 5) notes << "; ...";
  notes << '.';
  result.notes = notes.str();
  return result;
}

}  // namespace hemiface::bench
