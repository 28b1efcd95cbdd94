#pragma once
// The tracking policy of the trackers that fit a user-trained model (AAM, ASM), shared so
// they find, follow and lose faces by the same rules:
//   * Detection (dlib HOG) on the first frame, on every still photo and after loss; the
//     model's mean shape is placed in the box by the box relation measured at training and
//     fitted (the fit function is told it starts from a detection, and may refit).
//   * Otherwise the fit starts from the previous frame's landmarks.
//   * Loss: the fit's error above `error_limit`; the sanity checks of track_checks.h; and
//     the detector's confirmation (FaceConfirmation) every `verify_interval` frames, or at
//     once when the face patch changes. On loss the same frame is re-detected; if no face
//     is found, or the fit from the detection fails the error check, the frame is success = 0.
//   * confidence = min(1, error_reference / this frame's error).
// Or, with a start tracker (--init dlib), every frame is fitted from that tracker's landmarks
// on it: the start tracker finds, follows and loses the face by its own rules, and a frame
// whose fit's error passes `error_limit` fails, saying so.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "backends/common/face_detector.h"
#include "backends/common/track_checks.h"
#include "framework/core/frame.h"
#include "framework/core/tracker.h"
#include "framework/geometry/landmark_scheme.h"

namespace hemiface {

// One model fit: the landmarks (image coordinates) and the model's error measure for them
// (lower is better; NaN or infinity for a fit that failed).
struct ModelFit {
  Points shape;
  double error = 0;
};

struct ModelTrackingOptions {
  FaceDetectorOptions detector;
  int verify_interval = 10;
  FaceBoxRelation box_relation;  // the model's
  Points unit_mean;              // the model's mean shape (centred, unit RMS size)
  double error_reference = 1;    // a typical training error (the 95th percentile), > 0
  double error_limit = 8;        // loss above this error

  // The options of a tracker of `model` (AamModel, AsmModel: box_relation(),
  // shape_model()) whose typical error is `error_reference` and which loses the face above
  // `limit_factor` times that.
  template <typename Model>
  static ModelTrackingOptions For(const Model& model, const FaceDetectorOptions& detector, int verify_interval,
                                  double error_reference, double limit_factor) {
    ModelTrackingOptions t;
    t.detector = detector;
    t.verify_interval = verify_interval;
    t.box_relation = model.box_relation();
    t.unit_mean = model.shape_model().mean();
    t.error_reference = error_reference;
    t.error_limit = limit_factor * error_reference;
    return t;
  }
};

class ModelTracking {
 public:
  // Fits the model in `image` from `start` (image coordinates); `from_detection` when the
  // start is the mean shape placed in a detector box.
  using FitFunction = std::function<ModelFit(const cv::Mat& image, const Points& start, bool from_detection)>;

  ModelTracking(const LandmarkScheme& scheme, const ModelTrackingOptions& options);

  TrackResult Track(const Frame& frame, const FitFunction& fit);

  // From now on every frame starts from `start`'s landmarks (see above); `name` names it in
  // messages ("dlib").
  void StartFrom(std::unique_ptr<Tracker> start, const std::string& name);
  // The start tracker's Describe(), or null without one.
  nlohmann::json StartDescription() const;

  // Counts of detections, confirmations and losses so far, for Describe().
  nlohmann::json RunCounts() const;

  // What it carries from frame to frame (the previous fit, the confirmation's reference look,
  // the counts; the start tracker's own state), for its tracker's SaveState / RestoreState
  // (framework/core/tracker.h): std::nullopt when a start tracker cannot save its state.
  std::optional<std::string> SaveState() const;
  // Throws Error(kData) for bytes SaveState did not write.
  void RestoreState(const std::string& state);

 private:
  TrackResult Succeed(const ModelFit& fit);
  // The fit failed or its error passes the loss limit.
  bool TooLarge(const ModelFit& fit) const;
  TrackResult TrackFromStart(const Frame& frame, const FitFunction& fit);

  ModelTrackingOptions options_;
  FaceDetector detector_;
  FaceConfirmation confirmation_;
  bool tracking_ = false;
  Points previous_;
  std::unique_ptr<Tracker> start_;
  std::string start_name_;
  struct {
    int64_t full_detections = 0, losses = 0, fits_rejected = 0, starts = 0, starts_failed = 0;
  } counts_;
};

}  // namespace hemiface
