// The movement measure's neutral face (see neutral_face.h).

#include "cli/neutral_face.h"

#include <sstream>
#include <string>

#include "framework/io/pts_io.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"

namespace hemiface::cli {
namespace {

std::string Number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// The automatic neutral face: the most typical low-motion frame of the window.
void ChooseAutomaticNeutral(const MeasureSettings& s, const std::vector<TrackedFrame>& frames, MovementOptions* m) {
  std::vector<NeutralCandidate> candidates;
  for (const TrackedFrame& f : frames)
    if (f.timestamp_s < s.neutral_window - 1e-9) candidates.push_back({f.index, f.track.success, f.track.landmarks.points});
  const int chosen = ChooseNeutralFrame(candidates);
  if (chosen < 0)
    throw Error(ErrorKind::kData, "no face in the first " + Number(s.neutral_window) +
                                      " s to choose a neutral face from; give --neutral-frame or --neutral-landmarks");
  m->neutral = candidates[static_cast<size_t>(chosen)].points;
  m->neutral_origin = {{"rule", "automatic: the most typical low-motion frame of the first " +
                                    Number(s.neutral_window) + " s (frames at most the median frame-to-frame change, "
                                    "nearest the median shape after similarity alignment)"},
                       {"frame", candidates[static_cast<size_t>(chosen)].frame},
                       {"frames_searched", candidates.size()}};
}

// The neutral face --neutral-frame or --neutral-time names.
void TakeGivenNeutral(const MeasureSettings& s, const std::vector<TrackedFrame>& frames, MovementOptions* m) {
  const std::string which = s.neutral_frame >= 0 ? "frame " + std::to_string(s.neutral_frame)
                                                  : "time " + Number(s.neutral_time) + " s";
  const TrackedFrame* wanted = nullptr;
  for (const TrackedFrame& f : frames)
    if (!wanted && (s.neutral_frame >= 0 ? f.index == s.neutral_frame : f.timestamp_s >= s.neutral_time - 1e-9)) wanted = &f;
  if (!wanted) throw Error(ErrorKind::kUsage, "neutral " + which + " is past the end of the input");
  if (!wanted->track.success)
    throw Error(ErrorKind::kData, "neutral " + which + " (frame " + std::to_string(wanted->index) + ") has no face (" +
                                      wanted->track.message + "); choose another");
  m->neutral = wanted->track.landmarks.points;
  m->neutral_origin = {{"rule", s.neutral_frame >= 0 ? "--neutral-frame" : "--neutral-time"}, {"frame", wanted->index}};
}

// Movement in the head's frame: the neutral face seen from the front. A neutral frame of the
// input is fitted as the main pass will fit it (from frame 0 on), so that its own movement is
// 0; one from a file on its own.
void FitNeutralPose(const HeadPoseStage& pose, const std::vector<TrackedFrame>& frames, MovementOptions* m) {
  std::vector<const Landmarks*> sequence;
  const int64_t neutral_frame = m->neutral_origin.value("frame", int64_t{-1});
  for (const TrackedFrame& f : frames) {
    if (f.index > neutral_frame) break;
    sequence.push_back(f.track.success ? &f.track.landmarks : nullptr);
  }
  const HeadPose neutral = neutral_frame >= 0 && !sequence.empty() && sequence.back()
                               ? pose.FitAsInSequence(sequence)
                               : pose.FitOne(Landmarks::AllVisible(m->neutral));
  if (!neutral.success)
    throw Error(ErrorKind::kData, "the neutral face's head pose could not be fitted (" + neutral.message +
                                      "); choose another neutral face, or give --pose-correction none");
  m->neutral = neutral.frontal;
  m->neutral_px_per_mm = neutral.px_per_mm;
  m->neutral_yaw = neutral.euler.y();
  m->pose_corrected = true;
  m->neutral_origin["head_pose"] = {{"pose_Rx", neutral.euler.x()}, {"pose_Ry", neutral.euler.y()}, {"pose_Rz", neutral.euler.z()}};
}

}  // namespace

MovementOptions NeutralFace(const MeasureSettings& s, const LandmarkScheme& scheme, const PrePassNeeds& needs,
                            const std::vector<TrackedFrame>& frames, const HeadPoseStage* pose) {
  MovementOptions m;
  m.allow_scale = s.movement_scale;
  m.include_midline = !s.movement_no_midline;
  if (!s.neutral_landmarks.empty()) {
    m.neutral = ReadPts(s.neutral_landmarks, scheme.num_points);
    m.neutral_origin = {{"rule", "landmark file"}, {"path", s.neutral_landmarks}, {"sha256", Sha256OfFile(s.neutral_landmarks)}};
  } else if (needs.automatic_neutral) {
    ChooseAutomaticNeutral(s, frames, &m);
  } else {
    TakeGivenNeutral(s, frames, &m);
  }
  if (pose) FitNeutralPose(*pose, frames, &m);
  return m;
}

}  // namespace hemiface::cli
