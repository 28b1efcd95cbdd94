#pragma once
// The AAM tracker: a user-trained Active Appearance Model (backends/aam/aam_model.h) fitted
// to every frame.
//
// Tracking policy: backends/common/model_tracking.h, shared with the ASM tracker. Here the
// fit from a detection is done twice (the second from the first's result, in a crop centred
// on it); the error is the fit residual (the report's L1 measure per pixel), and the loss
// limit `max_residual` times the model's 95th-percentile training residual; confidence =
// min(1, training residual p95 / this frame's residual).

#include <memory>
#include <string>

#include "backends/common/face_detector.h"
#include "backends/dlib/dlib_tracker.h"
#include "framework/core/tracker.h"

namespace hemiface {

struct AamTrackerOptions {
  std::string model_path;             // from `hemiface train --tracker aam` (required)
  std::string fitter = "project-out"; // project-out (fast), alternating or regression
  FaceDetectorOptions detector;
  int verify_interval = 10;           // frames between detector confirmations (1 = every frame)
  double max_residual = 8.0;          // loss above this many times the training residual p95
  int max_iterations = 20;            // per pyramid level

  // Where each fit starts: "box" (the model's mean shape in the detector's box on the first
  // frame and after a loss, else the previous frame's landmarks) or "dlib" (every frame from
  // the dlib tracker's landmarks, with `init_dlib`: the model refines them).
  std::string init = "box";
  DlibTrackerOptions init_dlib;

  bool Check(std::string* error) const;
};

// Loads the model. Throws Error(kModel) if it is missing, corrupt, of another format
// version or not for the iBUG 68 scheme; Error(kUsage) for bad options.
std::unique_ptr<Tracker> CreateAamTracker(const AamTrackerOptions& options);

}  // namespace hemiface
