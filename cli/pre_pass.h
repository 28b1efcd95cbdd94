#pragma once
// The pre-pass: the first frames of the input, tracked before the main pass starts (which
// streams, so it cannot look ahead), for the pose step's identity and the movement measure's
// neutral face. The main pass's tracker continues after them with their results
// (ContinuedTracker), so they are tracked once.

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/measure_options.h"
#include "framework/core/frame.h"
#include "framework/core/tracker.h"
#include "framework/geometry/landmarks.h"
#include "framework/io/video_source.h"

namespace hemiface::cli {

// One frame of the pre-pass.
struct TrackedFrame {
  int64_t index = -1;
  double timestamp_s = 0;
  TrackResult track;
};

// The identity of the pose step is fitted on the frames of the first kIdentityWindowS seconds.
constexpr double kIdentityWindowS = 3.0;

// What the pre-pass must see: the identity window, and for movement the neutral frame (or
// the automatic neutral's window).
struct PrePassNeeds {
  bool identity = false;
  bool movement = false;
  bool automatic_neutral = false;
  int64_t neutral_frame = -1;
  double neutral_time = -1, neutral_window = 0;

  // Whether there is anything to track before the main pass.
  bool any() const { return identity || movement; }
  // Whether tracking may stop before `frame`, given that `found_neutral` is set.
  bool Done(const Frame& frame, bool found_neutral) const {
    const bool identity_done = !identity || frame.timestamp_s >= kIdentityWindowS - 1e-9;
    const bool neutral_done = !movement || (automatic_neutral ? frame.timestamp_s >= neutral_window - 1e-9 : found_neutral);
    return identity_done && neutral_done;
  }
  bool IsNeutral(const Frame& frame) const {
    return neutral_frame >= 0 ? frame.index == neutral_frame : frame.timestamp_s >= neutral_time - 1e-9;
  }
};

// What a run of `measure_names` with `s` needs of the pre-pass (`identity`: the pose step is
// on). Error(kUsage) for a negative --neutral-frame or --neutral-time, or a --neutral-window
// not > 0, when the movement measure looks for its neutral face in the input.
PrePassNeeds PrePassNeedsOf(const MeasureSettings& s, const std::vector<std::string>& measure_names, bool identity);

// The pre-pass's frames and its description for summary.json ("pre_pass": frames, seconds,
// why; null without a pre-pass).
struct PrePass {
  std::vector<TrackedFrame> frames;
  nlohmann::json description;
};

// Tracks the first frames `needs` asks for, from a fresh source of `open_source`, with `tracker`
// (which the main pass then continues). Nothing without needs.any().
PrePass RunPrePass(const PrePassNeeds& needs, const std::function<std::unique_ptr<VideoSource>()>& open_source,
                   Tracker& tracker);

// The landmarks of the identity window's tracked frames, for HeadPoseStage::FitIdentity.
std::vector<Landmarks> IdentityFrames(const std::vector<TrackedFrame>& frames);

// The main pass's tracker after a pre-pass: the pre-pass's own tracker, which gives back its
// results for the frames it tracked instead of tracking them again, then tracks on from the
// frame after them. A tracker is deterministic, so a fresh one would find the same results
// and be left in the same state (its run counts included). requires: frames from 0 on, in
// order (a run from the start, not a resumed one).
class ContinuedTracker final : public Tracker {
 public:
  ContinuedTracker(Tracker* tracker, const std::vector<TrackedFrame>& first);
  TrackResult Track(const Frame& frame) override;
  const LandmarkScheme& scheme() const override { return tracker_->scheme(); }
  nlohmann::json Describe() const override { return tracker_->Describe(); }
  // The pre-pass's tracker's: while the frames it tracked are given back, it stands after
  // them, as it does again in a resumed run after its own pre-pass.
  std::optional<std::string> SaveState() const override { return tracker_->SaveState(); }
  void RestoreState(const std::string& state) override { tracker_->RestoreState(state); }

 private:
  Tracker* tracker_;
  std::vector<TrackResult> first_;
};

}  // namespace hemiface::cli
