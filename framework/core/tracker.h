#pragma once
// Tracker: landmarks of one face per frame.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "framework/core/frame.h"
#include "framework/geometry/head_pose.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"
#include "framework/util/errors.h"

namespace hemiface {

// The outcome of tracking one frame. A frame without a face is a value, not an exception.
struct TrackResult {
  bool success = false;      // landmarks are valid for this frame
  double confidence = 0.0;   // in [0, 1]; meaning is backend-specific, stated in its description
  std::string message;       // why success is false ("no face detected", "lost track: ...")
  Landmarks landmarks;       // scheme().num_points rows when success, else empty
  // Set by the pipeline's pose stage (HeadPoseStage) after tracking, never by a tracker;
  // empty when the run has no pose step or the frame has no landmarks.
  std::optional<HeadPose> pose;
  // The pose the tracker's input reports for this frame, when it has one (replay of a file
  // with pose columns); empty otherwise.
  std::optional<ReportedPose> reported_pose;
};

class Tracker {
 public:
  Tracker() = default;
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;
  virtual ~Tracker() = default;

  // Tracks the face in `frame`. Frames arrive in order; a frame with starts_sequence set
  // must not use state from earlier frames (it is a new photo or a new sequence).
  // ensures: result.success implies result.landmarks.size() == scheme().num_points.
  // Failure semantics: a frame without a usable face returns success = false and a message;
  // exceptions only for I/O or configuration problems (Error).
  // Thread safety: not thread safe; one instance per thread.
  virtual TrackResult Track(const Frame& frame) = 0;

  // The markup of the landmarks this tracker returns.
  virtual const LandmarkScheme& scheme() const = 0;

  // Everything that determined the results (options with defaults, model path and hash),
  // written into summary.json.
  virtual nlohmann::json Describe() const = 0;

  // What this tracker carries from one frame to the next (the previous landmarks, the
  // reference look of the face, its run counts), as bytes, so that a run stopped after a
  // frame can go on exactly as it would have: RestoreState of these bytes on a tracker made
  // with the same options and model makes it track the next frames, and Describe them, as
  // this one would. std::nullopt: this tracker cannot (a resumed run then starts it afresh).
  // Called between frames, from the thread that calls Track.
  virtual std::optional<std::string> SaveState() const { return std::nullopt; }
  // requires: SaveState of a tracker of the same kind, options and model gave `state`.
  // Throws Error(kData) for bytes it cannot read, and when SaveState gives std::nullopt.
  virtual void RestoreState(const std::string& state) {
    (void)state;
    throw Error(ErrorKind::kData, "this tracker cannot restore a saved state");
  }
};

}  // namespace hemiface
