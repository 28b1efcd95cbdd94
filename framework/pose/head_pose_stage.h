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

#include "framework/core/measure.h"
#include "framework/core/tracker.h"
#include "framework/pose/face_model_3d.h"
#include "framework/pose/head_pose_fitter.h"
#include "framework/pose/tracker_pose_bias.h"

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
  // frame's frontal view (framework/pose/tracker_pose_bias.h); null: none. Not owned: it must
  // outlive the stage (the built-in tables are static).
  const TrackerPoseBias* tracker_bias = nullptr;
  // The landmarks' turn, measured on the video itself. Where a tracker puts a landmark in the
  // frontal view can still move with the yaw, in a way that differs from face to face and
  // that neither the 3-D model nor one tracker table for all faces follows: the jaw points lie
  // on the visible outline, which slides over the face (even the true silhouette does not
  // follow the model's outline exactly), and an identity fitted near the mean face puts the
  // other points at a depth that is not quite theirs (docs/pose.md). So each fitted frame's
  // frontal points have removed from them their displacement in proportion to the yaw
  // (pose_Ry): a least-squares slope per point and axis over this video's fitted frames so
  // far, the frame itself included (causal: the output streams), shrunk toward 0 by
  // `turn_calibration_prior_rad2` (added to the sum of squared yaw deviations). A constant
  // asymmetry is kept, as is one that does not go with the turn's direction; one that the
  // subject shows only when turned to one side is partly taken for the turn. Frames beyond
  // the yaw limit do not enter the slope; a frame that starts a sequence (each photo of an
  // image folder of stills) starts it again. "all" (the 68 points), "jaw" (0-16), "none".
  std::string turn_calibration = "all";
  double turn_calibration_prior_rad2 = 0.01;
  // Frames whose fitted one-sided expressions (the fit's expressions named *_L or *_R) reach
  // this weight do not enter the slope (they are still corrected): a one-sided expression
  // shown while the head is turned is then not taken for the turn. 1 or more: every frame.
  double turn_calibration_max_expression = 0.5;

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
  // As Process, for a frame an earlier run measured (a resumed run's frames done, with their
  // landmarks from frames.csv, in order from the first): the fit's warm start and the turn
  // calibration (HeadPoseStageOptions) carry on from it as in the uninterrupted run (up to
  // the landmarks' rounding in frames.csv); the counts are not changed.
  void Replay(const Frame& frame, TrackResult* track);

  // What the stage carries from frame to frame (the previous fit, the turn calibration's
  // sums, the counts), as bytes, so that a run stopped after a frame goes on exactly
  // (framework/core/tracker.h's SaveState). RestoreState is for a stage made with the same model,
  // options and identity; it throws Error(kData) for bytes SaveState did not write.
  std::string SaveState() const;
  void RestoreState(const std::string& state);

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

  void Run(const Frame& frame, TrackResult* track, bool count);
  // Removes the video's turn slopes from `pose->frontal` after adding the frame to them (see
  // HeadPoseStageOptions::turn_calibration). A frame whose index is not beyond the last one
  // added (a resumed run's warm-up, replaying frames added already) is corrected without
  // being added again.
  void CalibrateTurn(int64_t frame_index, HeadPose* pose);
  // The calibrated points' slopes on the yaw so far (rows: turn_points_; over the
  // inter-ocular distance per radian); empty before any frame.
  Points TurnSlopes() const;
  // The sum of squared deviations of the added frames' yaws from their mean (rad^2).
  double TurnYawSquares() const;
  void ResetTurnCalibration();

  const FaceModel3d& model_;
  HeadPoseStageOptions options_;
  // The turn slopes' sums, over the inter-ocular distance, centred on the outer eye corners'
  // midpoint: frames, yaw, yaw^2, and per calibrated point x and y and their products with the yaw.
  std::vector<int> turn_points_;
  std::vector<Eigen::Index> one_sided_;  // the fit's one-sided expressions, by index
  int64_t turn_frames_ = 0, turn_last_frame_ = -1;
  double turn_sum_yaw_ = 0, turn_sum_yaw2_ = 0;
  Points turn_sum_, turn_sum_yaw_x_;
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
