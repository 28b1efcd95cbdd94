#pragma once
// HeadPoseStage: the pipeline's pose step, after the tracker and before the measures
// (source -> tracker -> pose -> measures -> writers). Per tracked frame it fits the head's
// pose and expression to the landmarks (HeadPoseFitter), starting from the previous frame's
// fit, with one identity per video (FitIdentity, from the video's first frames), and puts the
// result in TrackResult::pose. It works after any tracker: it reads only landmarks.
//
// Also: CreatePoseColumns, the pose's columns in frames.csv (pose_success, pose_Tx, pose_Ty,
// pose_Tz in mm; pose_Rx, pose_Ry, pose_Rz in radians; pose_residual over the inter-ocular
// distance; OpenFace's names), written like a measure's so statistics and resume treat
// them alike. It computes nothing: it reports the stage's result.

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "framework/face_model_3d.h"
#include "framework/head_pose_fitter.h"
#include "framework/measure.h"
#include "framework/tracker.h"
#include "framework/tracker_pose_bias.h"

namespace hemiface {

struct HeadPoseStageOptions {
  HeadPoseFitOptions fit;
  // Camera focal length in pixels; 0: OpenFace's default, 500 * image width / 640.
  double focal_length_px = 0;
  // Frames turned further than this (|pose_Ry|, degrees) get no measure values.
  double max_yaw_deg = 35;
  // Identity frames: at most this many, evenly spaced over the frames FitIdentity is given.
  int identity_frames = 30;
  // A tracker's misplacement of the landmarks as the head turns, removed from every fitted
  // frame's frontal view (framework/tracker_pose_bias.h); null: none. Not owned: it must
  // outlive the stage (the built-in tables are static).
  const TrackerPoseBias* tracker_bias = nullptr;

  bool Check(const FaceModel3d& model, std::string* error) const;
};

class HeadPoseStage {
 public:
  // `width`, `height`: the input's image size, for the default camera when a frame has no
  // image (landmarks replayed without video). Throws Error(kUsage) when options.Check fails
  // or no image size is known.
  HeadPoseStage(const FaceModel3d& model, const HeadPoseStageOptions& options, int width, int height);
  HeadPoseStage(const HeadPoseStage&) = delete;
  HeadPoseStage& operator=(const HeadPoseStage&) = delete;

  // Fits the video's identity from tracked landmarks of its first frames (failed frames
  // skipped). Returns the number of frames it used.
  int FitIdentity(const std::vector<Landmarks>& frames);

  // One set of landmarks fitted on its own (a fresh start; the counts are not changed), with
  // the stage's camera: e.g. a neutral face from a file.
  HeadPose FitOne(const Landmarks& landmarks) const;
  // The last of a video's first frames (null: no landmarks), fitted as Process fits them
  // from the first frame on, so that it is the same fit as the main pass will make: e.g. the
  // neutral frame. The counts are not changed.
  HeadPose FitAsInSequence(const std::vector<const Landmarks*>& frames) const;

  // Sets track->pose when track->success (unset otherwise). A frame with starts_sequence, or
  // after a frame without a fit, starts afresh. Not thread safe: one stage per pipeline lane.
  void Process(const Frame& frame, TrackResult* track);

  const Camera& camera() const { return camera_; }
  // The camera, model, identity and options, for summary.json.
  nlohmann::json Describe() const;
  // This stage's counts so far: frames fitted, excluded (beyond the yaw limit, among the
  // fitted), failed (with their reasons); and, when frames came with a reported pose (a
  // replayed file's), how the fitted angles agree with it (frames, mean absolute difference
  // in degrees and Pearson r per angle).
  nlohmann::json RunCounts() const;

 private:
  // The fitter's fit, with the tracker bias removed from its frontal view.
  HeadPose Fit(const Landmarks& landmarks, const Camera& camera, PoseFitState* state) const;

  const FaceModel3d& model_;
  HeadPoseStageOptions options_;
  HeadPoseFitter fitter_;
  Camera camera_;
  PoseFitState state_;
  int identity_frames_used_ = 0, identity_frames_given_ = 0;
  int64_t fitted_ = 0, excluded_ = 0, failed_ = 0;
  std::map<std::string, int64_t> failure_reasons_;
  // Fitted and reported angles (degrees) of the frames that had both, per axis.
  std::vector<double> fitted_angles_[3], reported_angles_[3];
};

// The pose columns of frames.csv (see above); values empty where the frame has no pose.
std::unique_ptr<Measure> CreatePoseColumns(bool write_3d, int num_points);

}  // namespace hemiface
