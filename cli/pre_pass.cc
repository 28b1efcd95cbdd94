// The frames tracked before the main pass (see pre_pass.h).

#include "cli/pre_pass.h"

#include <algorithm>
#include <cassert>
#include <chrono>

#include "framework/util/errors.h"

namespace hemiface::cli {
namespace {

// Tracks the first frames of the input with a fresh source and the given tracker, until
// `needs` is met or the input ends.
std::vector<TrackedFrame> TrackFirstFrames(const PrePassNeeds& needs, const std::function<std::unique_ptr<VideoSource>()>& open_source,
                                           Tracker& tracker) {
  std::unique_ptr<VideoSource> source = open_source();
  std::vector<TrackedFrame> frames;
  bool found_neutral = false;
  Frame frame;
  while (source->Next(&frame)) {
    if (needs.Done(frame, found_neutral)) break;
    TrackedFrame tracked;
    tracked.index = frame.index;
    tracked.timestamp_s = frame.timestamp_s;
    if (frame.decode_error.empty()) {
      tracked.track = tracker.Track(frame);
    } else {
      tracked.track.message = frame.decode_error;
    }
    if (needs.movement && !needs.automatic_neutral && needs.IsNeutral(frame)) found_neutral = true;
    frames.push_back(std::move(tracked));
  }
  return frames;
}

}  // namespace

PrePassNeeds PrePassNeedsOf(const MeasureSettings& s, const std::vector<std::string>& measure_names, bool identity) {
  PrePassNeeds needs;
  needs.identity = identity;
  needs.movement = std::find(measure_names.begin(), measure_names.end(), "movement") != measure_names.end() &&
                   s.neutral_landmarks.empty();
  if (needs.movement) {
    if (s.neutral_frame < -1 || (s.neutral_time < 0 && s.neutral_time != -1))
      throw Error(ErrorKind::kUsage, "--neutral-frame and --neutral-time must be >= 0");
    if (!(s.neutral_window > 0)) throw Error(ErrorKind::kUsage, "--neutral-window must be > 0");
    needs.automatic_neutral = s.neutral_frame < 0 && s.neutral_time < 0;
    needs.neutral_frame = s.neutral_frame;
    needs.neutral_time = s.neutral_time;
    needs.neutral_window = s.neutral_window;
  }
  return needs;
}

PrePass RunPrePass(const PrePassNeeds& needs, const std::function<std::unique_ptr<VideoSource>()>& open_source,
                   Tracker& tracker) {
  PrePass pre_pass;
  if (!needs.any()) return pre_pass;
  const auto start = std::chrono::steady_clock::now();
  pre_pass.frames = TrackFirstFrames(needs, open_source, tracker);
  pre_pass.description = {{"frames", pre_pass.frames.size()},
                          {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()},
                          {"why", needs.identity ? "the pose step's identity from the first frames" : "the neutral face"}};
  return pre_pass;
}

std::vector<Landmarks> IdentityFrames(const std::vector<TrackedFrame>& frames) {
  std::vector<Landmarks> identity_frames;
  for (const TrackedFrame& f : frames)
    if (f.track.success && f.timestamp_s < kIdentityWindowS - 1e-9) identity_frames.push_back(f.track.landmarks);
  return identity_frames;
}

ContinuedTracker::ContinuedTracker(Tracker* tracker, const std::vector<TrackedFrame>& first) : tracker_(tracker) {
  for (const TrackedFrame& f : first) {
    assert(f.index == static_cast<int64_t>(first_.size()));
    first_.push_back(f.track);
  }
}

TrackResult ContinuedTracker::Track(const Frame& frame) {
  if (frame.index >= 0 && frame.index < static_cast<int64_t>(first_.size())) return first_[static_cast<size_t>(frame.index)];
  return tracker_->Track(frame);
}

}  // namespace hemiface::cli
