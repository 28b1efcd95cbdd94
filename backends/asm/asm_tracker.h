#pragma once
// The ASM tracker: a user-trained Active Shape Model (backends/asm/asm_model.h) searched in
// every frame (asm_fitter.h): along its profiles, or by its learnt regression cascade when it
// was trained with `--asm-fitter regression` (regression_search.h).
//
// Tracking policy: backends/common/model_tracking.h, shared with the AAM tracker. The error
// is the profile fit quality (mean Mahalanobis distance of the landmarks' profiles to their
// models at the finest level); the loss limit is `max_distance` times the model's
// distance_reference() (the profile search: the 95th-percentile training distance; the
// learnt search: that of its fits on held-out training images); confidence =
// min(1, distance_reference / this frame's distance).

#include <memory>
#include <string>

#include "backends/common/face_detector.h"
#include "backends/dlib/dlib_tracker.h"
#include "framework/core/tracker.h"

namespace hemiface {

struct AsmTrackerOptions {
  std::string model_path;     // from `hemiface train --tracker asm` (required)
  FaceDetectorOptions detector;
  int verify_interval = 10;   // frames between detector confirmations (1 = every frame)
  double max_distance = 4.0;  // loss above this many times the training distance p95
  int max_iterations = 8;     // search iterations per pyramid level
  int search_half_length = 2; // candidate offsets -m..m px along each normal

  // Where each fit starts: "box" (the model's mean shape in the detector's box on the first
  // frame and after a loss, else the previous frame's landmarks) or "dlib" (every frame from
  // the dlib tracker's landmarks, with `init_dlib`: the model refines them).
  std::string init = "box";
  DlibTrackerOptions init_dlib;

  bool Check(std::string* error) const;
};

// Loads the model. Throws Error(kModel) if it is missing, corrupt, of another format
// version or not for the iBUG 68 scheme; Error(kUsage) for bad options.
std::unique_ptr<Tracker> CreateAsmTracker(const AsmTrackerOptions& options);

}  // namespace hemiface
