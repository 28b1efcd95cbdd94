#pragma once
// The AAM tracker: a user-trained Active Appearance Model (backends/aam/aam_model.h) fitted
// to every frame.
//
// Tracking policy (the same detector and loss checks as the dlib tracker):
//   * Detection (dlib HOG) on the first frame, on every still photo and after loss; the
//     model's mean shape is placed in the box by the box relation measured at training, and
//     fitted twice (the second fit from the first's result, in a crop centred on it).
//   * Otherwise the fit starts from the previous frame's landmarks.
//   * Loss: the fit residual above `max_residual` times the model's 95th-percentile training
//     residual; the sanity checks of backends/common/track_checks; and a detector
//     confirmation around the face every `verify_interval` frames, or at once when the face
//     patch changes (NCC < 0.6). On loss the same frame is re-detected; if no face is found,
//     or the fit from the detection fails the residual check, the frame is success = 0.
//   * confidence = min(1, training residual p95 / this frame's residual).

#include <memory>
#include <string>

#include "backends/common/face_detector.h"
#include "framework/tracker.h"

namespace hemiface {

struct AamTrackerOptions {
  std::string model_path;             // from `hemiface train --tracker aam` (required)
  std::string fitter = "project-out"; // project-out (fast) or regression
  FaceDetectorOptions detector;
  int verify_interval = 10;           // frames between detector confirmations (1 = every frame)
  double max_residual = 8.0;          // loss above this many times the training residual p95
  int max_iterations = 20;            // per pyramid level

  bool Check(std::string* error) const;
};

// Loads the model. Throws Error(kModel) if it is missing, corrupt, of another format
// version or not for the iBUG 68 scheme; Error(kUsage) for bad options.
std::unique_ptr<Tracker> CreateAamTracker(const AamTrackerOptions& options);

}  // namespace hemiface
