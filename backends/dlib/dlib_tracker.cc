#include "backends/dlib/dlib_tracker.h"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/revision.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "backends/dlib/flat_shape_predictor.h"
#include "framework/errors.h"
#include "framework/file_hash.h"
#include "framework/procrustes.h"

namespace hemiface {
namespace {

constexpr int kNumPoints = 68;
constexpr double kVerifyIoU = 0.3;
constexpr double kMaxSizeChange = 1.3;
constexpr double kMinRmsSize = 8.0;
// In verification windows the face is scaled to about this many pixels (HOG window is 80).
constexpr double kVerifyFacePixels = 100.0;
// The tracked face is compared each frame with its look at the last (re-)detection; below
// this normalised cross-correlation the face is re-detected at once (a cut, an occlusion,
// the face leaving) instead of at the next verify_interval.
constexpr double kMinPatchSimilarity = 0.6;
constexpr int kPatchSize = 32;
// Passes through the landmark-derived box after a detection (it settles in 2-4 on 300-W faces).
constexpr int kMaxRefinements = 5;

struct Box {
  double cx = 0, cy = 0, side = 0;  // centre and side of a square box, in image pixels
  dlib::rectangle ToDlib() const {
    const double h = side / 2;
    return dlib::rectangle(std::lround(cx - h), std::lround(cy - h), std::lround(cx + h), std::lround(cy + h));
  }
  static Box FromDlib(const dlib::rectangle& r) {
    return {0.5 * (r.left() + r.right()), 0.5 * (r.top() + r.bottom()), 0.5 * (r.width() + r.height())};
  }
};

double IoU(const Box& a, const Box& b) {
  const double ix = std::max(0.0, std::min(a.cx + a.side / 2, b.cx + b.side / 2) - std::max(a.cx - a.side / 2, b.cx - b.side / 2));
  const double iy = std::max(0.0, std::min(a.cy + a.side / 2, b.cy + b.side / 2) - std::max(a.cy - a.side / 2, b.cy - b.side / 2));
  const double inter = ix * iy;
  return inter / (a.side * a.side + b.side * b.side - inter);
}

// Where dlib's detector puts its box relative to the landmarks (centroid, RMS size), so
// the tracker can hand the predictor the box the detector would have given. Measured by
// bench/dlib_box_relation_bench on 529 faces of ../shared/data/faces68/train (every 3rd
// image with one detection): dx = -0.008 (sd 0.09), dy = -0.143 (sd 0.12), side = 2.825
// (sd 0.24). Predicting from this box instead of the raw detection box lowered the mean NME
// on 533 other faces from 0.0288 to 0.0280 (also 0.0280 when refined until it settles), so
// detections are refined through it too.
struct BoxRelation {
  double dx = -0.008, dy = -0.143, side = 2.825;  // in units of the landmarks' RMS size

  Box Apply(const Points& points) const {
    const Eigen::Vector2d c = Centroid(points);
    const double size = RmsSize(points);
    return {c.x() + dx * size, c.y() + dy * size, side * size};
  }
};

const BoxRelation kDetectorBox;

struct Detection {
  Box box;
  double score = 0;
};

class DlibTrackerImpl final : public Tracker {
 public:
  explicit DlibTrackerImpl(const DlibTrackerOptions& options)
      : options_(options), scheme_(LandmarkScheme::IBug68()), detector_(dlib::get_frontal_face_detector()) {
    const std::string& path = options.model_path;
    if (!std::filesystem::exists(path))
      throw Error(ErrorKind::kModel, "dlib model '" + path + "' does not exist (install libdlib-data or pass --model)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorKind::kModel, "cannot read dlib model '" + path + "'");
    try {
      predictor_.Load(in);
    } catch (const std::exception& e) {
      throw Error(ErrorKind::kModel, "'" + path + "' is not a dlib shape predictor model (" + FirstLine(e.what()) + ")");
    }
    if (predictor_.num_parts() != kNumPoints)
      throw Error(ErrorKind::kModel, "dlib model '" + path + "' predicts " + std::to_string(predictor_.num_parts()) +
                                         " points; the dlib tracker needs the 68-point iBUG model");
    model_sha256_ = Sha256OfFile(path);
  }

  TrackResult Track(const Frame& frame) override {
    TrackResult result;
    if (frame.image.empty() || frame.image.type() != CV_8UC3) {
      tracking_ = false;
      result.message = "no image to track";
      return result;
    }
    dlib::cv_image<dlib::bgr_pixel> image(frame.image);
    std::string lost;
    if (tracking_ && !frame.starts_sequence && !options_.detect_every_frame) {
      Points points = Predict(image, kDetectorBox.Apply(previous_));
      lost = Implausible(points, frame.image);
      if (lost.empty()) {
        cv::Mat patch = FacePatch(frame.image, points);
        const bool changed = patch.dot(reference_patch_) < kMinPatchSimilarity;
        if (changed) ++counts_.appearance_changes;
        if (++frames_since_verify_ >= options_.verify_interval || changed) {
          frames_since_verify_ = 0;
          if (Verify(frame.image, kDetectorBox.Apply(points))) {
            reference_patch_ = std::move(patch);
          } else {
            lost = changed ? "lost track: the face changed and was not re-detected"
                           : "lost track: no face found at the tracked position";
          }
        }
        if (lost.empty()) return Succeed(std::move(points));
      }
    }
    tracking_ = false;
    Detection detection;
    if (!DetectFull(frame.image, &detection)) {
      result.message = lost.empty() ? "no face detected" : "no face detected (" + lost + ")";
      return result;
    }
    // Refine through the landmark-derived box until it settles, so a detected frame agrees
    // with the tracked frames that follow it (one pass can leave the mouth ~9 px wider).
    Points points = Predict(image, detection.box);
    Box box = kDetectorBox.Apply(points);
    for (int pass = 0; pass < kMaxRefinements; ++pass) {
      points = Predict(image, box);
      const Box next = kDetectorBox.Apply(points);
      const bool settled = std::hypot(next.cx - box.cx, next.cy - box.cy) < 0.5 && std::abs(next.side - box.side) < 0.5;
      box = next;
      if (settled) break;
    }
    score_ = detection.score;
    frames_since_verify_ = 0;
    reference_patch_ = FacePatch(frame.image, points);
    return Succeed(std::move(points));
  }

  const LandmarkScheme& scheme() const override { return scheme_; }

  nlohmann::json Describe() const override {
    return {{"model_path", options_.model_path},
            {"model_sha256", model_sha256_},
            {"face", options_.face},
            {"verify_interval", options_.verify_interval},
            {"detect_upsample", options_.detect_upsample},
            {"detect_threshold", options_.detect_threshold},
            {"detect_every_frame", options_.detect_every_frame},
            {"dlib_version", std::to_string(DLIB_MAJOR_VERSION) + "." + std::to_string(DLIB_MINOR_VERSION)},
            {"confidence", "1/(1+exp(-s)), s = HOG score of the latest detection confirming the face"},
            {"run_counts",
             {{"full_frame_detections", counts_.full_detections},
              {"verifications", counts_.verifications},
              {"verifications_failed", counts_.verifications_failed},
              {"appearance_changes", counts_.appearance_changes}}}};
  }

 private:
  static std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

  TrackResult Succeed(Points points) {
    TrackResult result;
    result.success = true;
    result.confidence = 1.0 / (1.0 + std::exp(-score_));
    previous_ = points;
    result.landmarks = Landmarks::AllVisible(std::move(points));
    tracking_ = true;
    return result;
  }

  Points Predict(const dlib::cv_image<dlib::bgr_pixel>& image, const Box& box) const {
    return predictor_.Predict(image, box.ToDlib());
  }

  // Returns a reason when the new landmarks cannot be the tracked face, else "".
  std::string Implausible(const Points& points, const cv::Mat& image) const {
    const Eigen::Vector2d c = Centroid(points);
    const double size = RmsSize(points);
    const Eigen::Vector2d previous_c = Centroid(previous_);
    const double previous_size = RmsSize(previous_);
    if (c.x() < 0 || c.y() < 0 || c.x() >= image.cols || c.y() >= image.rows) return "lost track: face left the image";
    if (size < kMinRmsSize) return "lost track: face too small";
    if (size > previous_size * kMaxSizeChange || size * kMaxSizeChange < previous_size)
      return "lost track: face size jumped";
    if ((c - previous_c).norm() > previous_size) return "lost track: face position jumped";
    return "";
  }

  // Runs the detector on `image` scaled by `scale`; boxes returned in original coordinates.
  std::vector<Detection> Detect(const cv::Mat& image, double scale, double offset_x, double offset_y) {
    cv::Mat scaled;
    if (scale != 1.0) {
      cv::resize(image, scaled, cv::Size(), scale, scale, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    } else {
      scaled = image;
    }
    std::vector<dlib::rect_detection> found;
    detector_(dlib::cv_image<dlib::bgr_pixel>(scaled), found, options_.detect_threshold);
    std::vector<Detection> detections;
    for (const dlib::rect_detection& d : found) {
      Box b = Box::FromDlib(d.rect);
      detections.push_back({{b.cx / scale + offset_x, b.cy / scale + offset_y, b.side / scale}, d.detection_confidence});
    }
    return detections;
  }

  bool DetectFull(const cv::Mat& image, Detection* chosen) {
    ++counts_.full_detections;
    const std::vector<Detection> detections = Detect(image, std::pow(2.0, options_.detect_upsample), 0, 0);
    if (detections.empty()) return false;
    auto key = [&](const Detection& d) {
      if (options_.face == "center") return -std::hypot(d.box.cx - image.cols / 2.0, d.box.cy - image.rows / 2.0);
      if (options_.face == "leftmost") return -d.box.cx;
      if (options_.face == "rightmost") return d.box.cx;
      return d.box.side;  // largest
    };
    *chosen = *std::max_element(detections.begin(), detections.end(),
                                [&](const Detection& a, const Detection& b) { return key(a) < key(b); });
    return true;
  }

  // Looks for the tracked face in a window two boxes wide around `expected` (the face moves
  // far less than half a box between frames; a smaller window keeps verification cheap).
  bool Verify(const cv::Mat& image, const Box& expected) {
    ++counts_.verifications;
    const double half = expected.side;
    const cv::Rect window = cv::Rect(static_cast<int>(expected.cx - half), static_cast<int>(expected.cy - half),
                                     static_cast<int>(2 * half), static_cast<int>(2 * half)) &
                            cv::Rect(0, 0, image.cols, image.rows);
    if (window.width < 16 || window.height < 16) return false;
    const double scale = kVerifyFacePixels / expected.side;
    for (const Detection& d : Detect(image(window), scale, window.x, window.y)) {
      if (IoU(d.box, expected) >= kVerifyIoU) {
        score_ = d.score;
        return true;
      }
    }
    ++counts_.verifications_failed;
    return false;
  }

  // The face cut out upright (eye corners 36-45 level) at a fixed size, grey, zero mean and
  // unit norm: the dot product of two patches is their normalised cross-correlation.
  static cv::Mat FacePatch(const cv::Mat& image, const Points& points) {
    const Eigen::Vector2d c = Centroid(points);
    const Eigen::Vector2d eyes = (points.row(45) - points.row(36)).transpose();
    const double angle = std::atan2(eyes.y(), eyes.x());
    // Patch pixels per image pixel: the patch spans +-2.2 RMS sizes around the centroid.
    const double scale = kPatchSize / (4.4 * RmsSize(points));
    const double a = scale * std::cos(-angle), b = scale * std::sin(-angle);
    const cv::Matx23d patch_from_image(a, -b, kPatchSize / 2.0 - (a * c.x() - b * c.y()),
                                       b, a, kPatchSize / 2.0 - (b * c.x() + a * c.y()));
    cv::Mat colour, grey, patch;
    cv::warpAffine(image, colour, patch_from_image, cv::Size(kPatchSize, kPatchSize), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(patch, CV_32F);
    patch -= cv::mean(patch)[0];
    const double norm = cv::norm(patch);
    if (norm > 1e-6) patch /= norm;  // a featureless patch stays all zero: similarity 0
    return patch;
  }

  DlibTrackerOptions options_;
  LandmarkScheme scheme_;
  dlib::frontal_face_detector detector_;
  FlatShapePredictor predictor_;
  std::string model_sha256_;

  bool tracking_ = false;
  Points previous_;
  double score_ = 0;
  int frames_since_verify_ = 0;
  cv::Mat reference_patch_;
  struct {
    int64_t full_detections = 0, verifications = 0, verifications_failed = 0, appearance_changes = 0;
  } counts_;
};

}  // namespace

bool DlibTrackerOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "dlib: " + what;
    return false;
  };
  if (model_path.empty()) return fail("model_path must not be empty");
  if (face != "largest" && face != "center" && face != "leftmost" && face != "rightmost")
    return fail("face must be one of largest, center, leftmost, rightmost; got '" + face + "'");
  if (verify_interval < 1) return fail("verify_interval must be >= 1, got " + std::to_string(verify_interval));
  if (detect_upsample < 0 || detect_upsample > 2) return fail("detect_upsample must be in [0, 2], got " + std::to_string(detect_upsample));
  if (!std::isfinite(detect_threshold)) return fail("detect_threshold must be finite");
  return true;
}

std::unique_ptr<Tracker> CreateDlibTracker(const DlibTrackerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  return std::make_unique<DlibTrackerImpl>(options);
}

}  // namespace hemiface
