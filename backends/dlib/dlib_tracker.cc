#include "backends/dlib/dlib_tracker.h"

#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/revision.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <opencv2/imgproc.hpp>

#include "backends/common/chimeric_face.h"
#include "backends/common/face_detector.h"
#include "backends/common/model_cache.h"
#include "backends/common/track_checks.h"
#include "backends/dlib/flat_shape_predictor.h"
#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr int kNumPoints = 68;
// Passes through the landmark-derived box after a detection (it settles in 2-4 on 300-W faces).
constexpr int kMaxRefinements = 5;

// Predicting from the box of the measured relation instead of the raw detection box
// lowered the mean NME on 533 faces of faces68 (not those it was measured on) from 0.0288 to
// 0.0280 (also 0.0280 when refined until it settles), so detections are refined through it.
const FaceBoxRelation kDetectorBox;

// A model file loaded once per process and shared by every dlib tracker that runs it (a run's
// pre-pass tracker and its main one, compare's lanes, batch's workers). Parsing the 100 MB
// pretrained model takes about 0.3 s and hashing it 0.1 s, so a process after the first maps
// the predictor from the model cache (backends/common/model_cache.h): its flat form, named by the
// model's SHA-256, which the cache remembers for the unchanged file. FlatShapePredictor::
// Predict is const and thread safe.
std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

struct LoadedModel {
  std::shared_ptr<const FlatShapePredictor> predictor;
  std::string sha256;
};

constexpr const char kFlatCacheKind[] = "dlib-predictor";

std::shared_ptr<const FlatShapePredictor> ParseModel(const std::string& path, const std::string& sha256) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kModel, "cannot read dlib model '" + path + "'");
  auto predictor = std::make_shared<FlatShapePredictor>();
  try {
    predictor->Load(in);
  } catch (const std::exception& e) {
    throw Error(ErrorKind::kModel, "'" + path + "' is not a dlib shape predictor model (" + FirstLine(e.what()) + ")");
  }
  if (predictor->num_parts() == kNumPoints) StoreInCache(kFlatCacheKind, sha256 + ".flat", predictor->SerializeFlat(sha256));
  return predictor;
}

std::shared_ptr<const FlatShapePredictor> MapCachedModel(const std::string& sha256) {
  const auto file = MappedFile::Open(CachePath(kFlatCacheKind, sha256 + ".flat"));
  if (!file) return nullptr;
  auto predictor = std::make_shared<FlatShapePredictor>();
  try {
    predictor->LoadFlat(file, sha256);
  } catch (const std::exception&) {
    return nullptr;  // damaged or of another format version: parsed anew and replaced
  }
  return predictor;
}

LoadedModel LoadModel(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path))
    throw Error(ErrorKind::kModel, "dlib model '" + path + "' does not exist (install libdlib-data or pass --model)");
  if (!fs::is_regular_file(path)) throw Error(ErrorKind::kModel, "dlib model '" + path + "' is not a file");
  const std::string key = FileIdentity(path);
  static std::mutex mutex;
  static std::map<std::string, LoadedModel> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = loaded.find(key); it != loaded.end()) return it->second;
  const std::string sha256 = CachedSha256OfFile(path);
  std::shared_ptr<const FlatShapePredictor> predictor = MapCachedModel(sha256);
  if (!predictor) predictor = ParseModel(path, sha256);
  if (predictor->num_parts() != kNumPoints)
    throw Error(ErrorKind::kModel, "dlib model '" + path + "' predicts " + std::to_string(predictor->num_parts()) +
                                       " points; the dlib tracker needs the 68-point iBUG model");
  LoadedModel model{std::move(predictor), sha256};
  loaded[key] = model;
  return model;
}

FaceDetectorOptions DetectorOptions(const DlibTrackerOptions& options) {
  FaceDetectorOptions detector;
  detector.face = options.face;
  detector.upsample = options.detect_upsample;
  detector.threshold = options.detect_threshold;
  return detector;
}

class DlibTrackerImpl final : public Tracker {
 public:
  explicit DlibTrackerImpl(const DlibTrackerOptions& options)
      : options_(options), scheme_(LandmarkScheme::IBug68()), detector_(DetectorOptions(options)),
        confirmation_(options.verify_interval, scheme_.normalisation_a, scheme_.normalisation_b) {
    const LoadedModel loaded = LoadModel(options.model_path);
    predictor_ = loaded.predictor;
    model_sha256_ = loaded.sha256;
    if (options_.mirror) box_relation_.dx = 0;
  }

  TrackResult Track(const Frame& frame) override {
    TrackResult result;
    if (frame.image.empty() || frame.image.type() != CV_8UC3) {
      tracking_ = false;
      result.message = "no image to track";
      return result;
    }
    if (options_.mirror) cv::flip(frame.image, mirrored_, 1);  // its own buffer: never the frame's
    const Views views{dlib::cv_image<dlib::bgr_pixel>(frame.image),
                      options_.mirror ? dlib::cv_image<dlib::bgr_pixel>(mirrored_) : dlib::cv_image<dlib::bgr_pixel>(),
                      frame.image.cols};
    std::string lost;
    if (tracking_ && !frame.starts_sequence && !options_.detect_every_frame) {
      Points points = Predict(views, box_relation_.Apply(previous_));
      lost = ImplausibleTrack(points, previous_, frame.image.size());
      if (lost.empty()) lost = confirmation_.Check(frame.image, points, box_relation_.Apply(points), &detector_, &score_);
      if (lost.empty()) return Succeed(Final(frame.image, std::move(points)));
    }
    tracking_ = false;
    FaceBox detection;
    ++full_detections_;
    if (!detector_.Detect(frame.image, &detection)) {
      result.message = lost.empty() ? "no face detected" : "no face detected (" + lost + ")";
      return result;
    }
    // Refine through the landmark-derived box until it settles, so a detected frame agrees
    // with the tracked frames that follow it (one pass can leave the mouth ~9 px wider).
    Points points = Predict(views, detection);
    FaceBox box = box_relation_.Apply(points);
    for (int pass = 0; pass < kMaxRefinements; ++pass) {
      points = Predict(views, box);
      const FaceBox next = box_relation_.Apply(points);
      const bool settled = std::hypot(next.cx - box.cx, next.cy - box.cy) < 0.5 && std::abs(next.side - box.side) < 0.5;
      box = next;
      if (settled) break;
    }
    score_ = detection.score;
    confirmation_.Start(frame.image, points);
    return Succeed(Final(frame.image, std::move(points)));
  }

  const LandmarkScheme& scheme() const override { return scheme_; }

  std::optional<std::string> SaveState() const override {
    std::ostringstream bytes;
    BinaryWriter out(bytes, "dlib tracker state");
    out.Value<uint8_t>(tracking_ ? 1 : 0);
    out.Matrix(previous_);
    out.Value(score_);
    out.Value(full_detections_);
    confirmation_.SaveState(&out);
    detector_.SaveState(&out);
    return bytes.str();
  }

  void RestoreState(const std::string& state) override {
    std::istringstream bytes(state);
    BinaryReader in(bytes, "dlib tracker state", ErrorKind::kData);
    tracking_ = in.Value<uint8_t>("tracking") != 0;
    previous_ = in.Matrix<double>("previous landmarks", -1, 2);
    score_ = in.Value<double>("score");
    full_detections_ = in.Value<int64_t>("full detections");
    confirmation_.RestoreState(&in);
    detector_.RestoreState(&in);
    in.Finish();
  }

  nlohmann::json Describe() const override {
    return {{"model_path", options_.model_path},
            {"model_sha256", model_sha256_},
            {"face", options_.face},
            {"verify_interval", options_.verify_interval},
            {"detect_upsample", options_.detect_upsample},
            {"detect_threshold", options_.detect_threshold},
            {"detect_every_frame", options_.detect_every_frame},
            {"box_samples", options_.box_samples},
            {"box_shift", DlibTrackerOptions::kBoxShift},
            {"mirror", options_.mirror},
            {"chimeric", options_.chimeric},
            {"dlib_version", std::to_string(DLIB_MAJOR_VERSION) + "." + std::to_string(DLIB_MINOR_VERSION)},
            {"confidence", "1/(1+exp(-s)), s = HOG score of the latest detection confirming the face"},
            {"run_counts",
             {{"full_frame_detections", full_detections_},
              {"detections_with_several_faces", detector_.detections_with_several_faces()},
              {"verifications", confirmation_.counts().verifications},
              {"verifications_failed", confirmation_.counts().verifications_failed},
              {"appearance_changes", confirmation_.counts().appearance_changes}}}};
  }

 private:
  TrackResult Succeed(Points points) {
    TrackResult result;
    result.success = true;
    result.confidence = 1.0 / (1.0 + std::exp(-score_));
    previous_ = points;
    result.landmarks = Landmarks::AllVisible(std::move(points));
    tracking_ = true;
    return result;
  }

  // The frame and, with options_.mirror, the frame mirrored left to right.
  struct Views {
    dlib::cv_image<dlib::bgr_pixel> image, mirrored;
    int width;
  };

  // The mean of the predictions from the box ensemble about `box`; with options_.mirror, also
  // from each box mirrored on the mirrored frame, the points taken back with their partners.
  Points Predict(const Views& views, const FaceBox& box) const {
    const Points direct = PredictEnsemble(views.image, box);
    if (!options_.mirror) return direct;
    // The mirror of a box centred at x is centred at width - 1 - x (pixel centres at whole
    // numbers, as MirroredLandmarks reflects them).
    const FaceBox reflected{views.width - 1 - box.cx, box.cy, box.side, box.score};
    return (direct + MirroredLandmarks(PredictEnsemble(views.mirrored, reflected), views.width, scheme_)) / 2;
  }

  // The mean of the predictions from the box ensemble about `box` on `image`.
  Points PredictEnsemble(const dlib::cv_image<dlib::bgr_pixel>& image, const FaceBox& box) const {
    // (dx, dy, scale) in units of the box side, in symmetric pairs after the box itself.
    static constexpr double kShift = DlibTrackerOptions::kBoxShift;
    static constexpr double kOffsets[7][3] = {{0, 0, 0},       {kShift, 0, 0}, {-kShift, 0, 0}, {0, kShift, 0},
                                              {0, -kShift, 0}, {0, 0, kShift}, {0, 0, -kShift}};
    Points sum = Points::Zero(kNumPoints, 2);
    for (int k = 0; k < options_.box_samples; ++k) {
      const FaceBox shifted{box.cx + kOffsets[k][0] * box.side, box.cy + kOffsets[k][1] * box.side,
                            box.side * (1 + kOffsets[k][2]), box.score};
      sum += predictor_->Predict(image, ToDlibRectangle(shifted));
    }
    return sum / options_.box_samples;
  }

  // The frame's landmarks: `points`, or with options_.chimeric each half's points read from
  // the face's chimera that kept that half (backends/common/chimeric_face.h), about the midline
  // fitted to `points`, from the box of `points` moved onto the midline; the midline points
  // stay those of `points` (a chimera puts them on the midline whatever the face does).
  Points Final(const cv::Mat& image, Points points) {
    if (!options_.chimeric) return points;
    const FaceMidline midline = FitFaceMidline(points, scheme_);
    FaceBox box = box_relation_.Apply(points);
    Eigen::Vector2d centre(box.cx, box.cy);
    centre -= midline.SignedDistance(centre) * midline.normal;
    box.cx = centre.x();
    box.cy = centre.y();
    // The predictor reads pixels within about a box side of the box's centre.
    const int half = static_cast<int>(std::ceil(box.side));
    const cv::Rect region(static_cast<int>(box.cx) - half, static_cast<int>(box.cy) - half, 2 * half + 1, 2 * half + 1);
    Points kept[2];
    for (int k = 0; k < 2; ++k) {
      MakeChimera(image, midline, k == 0 ? 1 : -1, region, &chimera_);
      if (options_.mirror) cv::flip(chimera_, mirrored_chimera_, 1);
      const Views views{dlib::cv_image<dlib::bgr_pixel>(chimera_),
                        options_.mirror ? dlib::cv_image<dlib::bgr_pixel>(mirrored_chimera_) : dlib::cv_image<dlib::bgr_pixel>(),
                        image.cols};
      kept[k] = Predict(views, box);
    }
    return CombineChimeras(points, kept[0], kept[1], scheme_);
  }

  DlibTrackerOptions options_;
  LandmarkScheme scheme_;
  FaceDetector detector_;
  std::shared_ptr<const FlatShapePredictor> predictor_;
  std::string model_sha256_;

  bool tracking_ = false;
  Points previous_;
  double score_ = 0;
  FaceConfirmation confirmation_;
  int64_t full_detections_ = 0;
  cv::Mat mirrored_;  // the mirrored frame (options_.mirror)
  cv::Mat chimera_, mirrored_chimera_;  // a chimera of the face and its mirror image (options_.chimeric)
  // kDetectorBox; with options_.mirror its mirror average (dx = 0), so that the box of a
  // mirrored face is the mirrored box and the tracker stays mirror-equivariant frame to frame
  // (dlib's -0.008 of the face's size puts it ~1 px off, which moves the predictor's points
  // by about as much).
  FaceBoxRelation box_relation_ = kDetectorBox;
};

}  // namespace

bool DlibTrackerOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "dlib: " + what;
    return false;
  };
  if (model_path.empty()) return fail("model_path must not be empty");
  if (verify_interval < 1) return fail("verify_interval must be >= 1, got " + std::to_string(verify_interval));
  if (box_samples != 1 && box_samples != 5 && box_samples != 7)
    return fail("box_samples must be 1, 5 or 7, got " + std::to_string(box_samples));
  return DetectorOptions(*this).Check(error, "dlib");
}

std::unique_ptr<Tracker> CreateDlibTracker(const DlibTrackerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  return std::make_unique<DlibTrackerImpl>(options);
}

}  // namespace hemiface
