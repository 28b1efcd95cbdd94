#pragma once
// The movement measure's neutral face for a run: which face it is (a landmark file, a frame
// given, or the automatic choice among the first frames) and, with the pose step, its pose.

#include <vector>

#include "cli/measure_options.h"
#include "cli/pre_pass.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/pose/head_pose_stage.h"
#include "measures/movement.h"

namespace hemiface::cli {

// The movement measure's options for a run with `s` on `scheme`: the neutral face from
// --neutral-landmarks, else from the pre-pass's `frames` (the frame --neutral-frame or
// --neutral-time names, or the automatic choice within --neutral-window). With the pose step
// (`pose` not null) the neutral face is seen from the front: a frame of the input fitted as
// the main pass will fit it, so that its own movement is 0; a landmark file's on its own.
// Error(kUsage) for a neutral frame past the end; Error(kData) when it has no face, none
// of the window has one, or its pose does not fit.
MovementOptions NeutralFace(const MeasureSettings& s, const LandmarkScheme& scheme, const PrePassNeeds& needs,
                            const std::vector<TrackedFrame>& frames, const HeadPoseStage* pose);

}  // namespace hemiface::cli
