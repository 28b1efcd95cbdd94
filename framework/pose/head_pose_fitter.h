#pragma once
// HeadPoseFitter: fits a FaceModel3d to one frame's 2-D landmarks with a perspective camera:
// rotation, translation and expression weights per frame (Levenberg-Marquardt in Eigen, a
// Gaussian prior on the expression weights, which are kept in [0, 1]), with identity weights
// fixed per video (FitIdentity, over several frames). Jaw points are matched to the model's
// outline as seen along each point's ray (ContourCircle), re-chosen at every iteration.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "framework/geometry/head_pose.h"
#include "framework/geometry/landmarks.h"
#include "framework/pose/face_model_3d.h"

namespace hemiface {

// The expressions HeadPoseFitOptions fits by default (see there).
std::vector<std::string> DefaultPoseExpressions();

struct HeadPoseFitOptions {
  // Identity modes fitted by FitIdentity (the model's first ones, by variance).
  int identity_modes = 60;
  // Gauss-Newton iterations of FitIdentity (every frame's pose and the identity together).
  int identity_rounds = 20;
  // Weight of the identity prior N(0, 1) per identity frame, against one frame's landmarks.
  // A tracker's landmarks differ from the model's points in the same way in every frame of
  // one face (where it puts a brow, the jaw), so many frames are not many observations; with
  // a weak prior (0.1) the identity explains those differences with weights of 5-20 SD and
  // the asymmetry follows the head's turn again (hemiface_pose_bench on talking_face: r 0.05
  // at 10, 0.58 at 0.1 for the inner points). 0.1 suits landmarks the model can produce
  // exactly (synthetic faces).
  double identity_prior_per_frame = 10;
  // Fit the identity within the mirror-symmetric part of the model's identity modes
  // (SymmetricIdentityModes), so the face's own asymmetry and any one-sided expression in the
  // identity frames stay in the landmarks' residual, where the measures read them, instead of
  // becoming the face's shape and depth. Needs a model whose mean face is mirror-symmetric.
  bool symmetric_identity = false;
  // Expected sd of a landmark's 2-D error, in mm at the face (weighs the priors).
  double noise_mm = 1.0;
  // Prior sd of an expression weight (weights in [0, 1]); 0 = no expression fit.
  double expression_sd = 0.5;
  // The model's expressions fitted, by name; empty: all of them. The default: the one-sided
  // smile, mouth stretch, inner and outer brow raise and blink, and the jaw opening. With all
  // 55 the fit took 0.84 ms a frame and the asymmetry followed the turn more (expressions such
  // as jawLeft or cheekPuff absorb the tracker's pose-dependent errors).
  std::vector<std::string> expressions = DefaultPoseExpressions();
  // Weight of each jaw-contour point against the other points. Low, so the jaw's outline
  // (where trackers and the outline model agree least) barely steers the pose, while each jaw
  // point's residual is still frontalised: on the 3-D phantoms' exact landmarks weight 1 let
  // it tilt the fitted pitch by up to 28 deg (inner points r 0.29-0.88 with the injected
  // asymmetry, 0.98-0.99 at 0.05); on real video it brings the fitted yaw closer to the nose
  // proxy (hemiface_pose_bench sweep of 0.02-1 in docs/pose.md).
  double contour_weight = 0.05;
  // How a jaw point's outline is found: "circle" (ContourCircle) or "strip" (ContourStrip).
  std::string contour_model = "circle";
  // strip: the outline is a soft maximum over the strip's offsets, of this width (mm).
  double strip_softness_mm = 0.5;
  // The same while the identity is fitted.
  double identity_contour_weight = 0.05;
  // Weigh the jaw points by how well they agree with the outline model on this video:
  // FitIdentity estimates their inverse-variance weight from its frames' residuals (the inner
  // points' mean squared residual over the jaw points', each over the frame's inter-ocular
  // distance) and uses it for both weights above when it is larger, up to
  // max_contour_weight. dlib's jaw lies 0.18-0.24 of the inter-ocular distance off the circle
  // outline (RMS) against 0.02-0.04 for the inner points on six real videos and seven 3-D
  // phantoms (the truth and dlib), an estimate of 0.010-0.030, so 0.05 holds there; landmarks
  // on the model's own outline (synthetic faces) reach 0.13-1 (docs/pose.md, The jaw).
  bool estimate_contour_weight = true;
  double max_contour_weight = 1;
  // FitIdentity fits each frame's expression weights (the prior and bounds above) with the
  // identity, instead of taking its frames to be neutral. An experiment, off by default: a
  // little better on real video, worse on the synthetic faces (docs/pose.md, Choices).
  bool identity_expressions = false;
  int max_iterations = 30;
  // A fit whose RMS residual exceeds this fraction of the inter-ocular distance has failed.
  double max_residual = 0.15;

  bool Check(const FaceModel3d& model, std::string* error) const;

  // The options for landmarks that follow the 3-D model's own points, with no tracker's
  // conventions in them (synthetic faces made from the model): the identity within the
  // model's mirror-symmetric identity modes (symmetric_identity) under a weak prior, 0.3 per
  // frame; the rest as the defaults. On the synthetic faces of head_pose_test (as videos, 120
  // people in three draws) every person meets issue 15's bars with them, and no person with
  // the defaults' prior of 10, which holds faces far from the mean near it; on a tracker's
  // landmarks a weak prior lets the identity absorb the tracker's conventions and breaks the
  // pose of expressive videos (docs/pose.md, Choices).
  static HeadPoseFitOptions ForExactLandmarks();
};

// The state a fit starts from (the previous frame's) and ends in.
struct PoseFitState {
  Eigen::Matrix3d camera_from_head = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // of the head frame's origin, mm
  Eigen::VectorXd expression;
  bool valid = false;
};

class HeadPoseFitter {
 public:
  // `model` must outlive the fitter. Throws Error(kUsage) when options.Check fails.
  HeadPoseFitter(const FaceModel3d& model, const HeadPoseFitOptions& options);

  // Identity weights used by Fit (size <= options.identity_modes), over the model's identity
  // modes or, with options.symmetric_identity, over their symmetric parts; default none (the
  // mean face).
  void set_identity(const Eigen::VectorXd& weights);
  const Eigen::VectorXd& identity() const { return identity_; }

  // Fits and sets the identity from several frames of one person, taken to be near neutral
  // (no expression is fitted meanwhile, so expressions cannot absorb the face's own shape):
  // Gauss-Newton over every frame's pose and the identity together, prior N(0, 1) on each
  // identity weight. Returns the number of frames whose fit then succeeds (0: the identity
  // is reset to the mean face).
  int FitIdentity(const std::vector<Landmarks>& frames, const Camera& camera);

  // Fits one frame. `state`: in, where to start (the previous frame's, if valid; else a
  // closed-form frontal start); out, the fitted state (valid = false when the fit failed).
  // Landmarks with visible = false or non-finite coordinates are left out; fewer than 6
  // points, collapsed points or a fit that does not converge give success = false with a
  // message. Thread safety: const, but not to be shared across threads with set_identity.
  HeadPose Fit(const Landmarks& landmarks, const Camera& camera, PoseFitState* state) const;

  const FaceModel3d& model() const { return model_; }
  // The fitted expressions, in the order of HeadPose::expression.
  const std::vector<std::string>& expression_names() const { return expression_names_; }
  const HeadPoseFitOptions& options() const { return options_; }
  // FitIdentity's estimate of the jaw points' inverse-variance weight before it was bounded
  // (see HeadPoseFitOptions::estimate_contour_weight; the weights in use: options()); NaN
  // before FitIdentity or without the estimate.
  double contour_weight_estimate() const { return contour_weight_estimate_; }

 private:
  // FitIdentity at the current options' weights; `fits`: each frame's fit with the identity
  // it sets.
  int FitIdentityOnce(const std::vector<Landmarks>& frames, const Camera& camera, std::vector<HeadPose>* fits);

  const FaceModel3d& model_;
  HeadPoseFitOptions options_;  // its jaw weights as FitIdentity last set them
  const double floor_contour_weight_, floor_identity_contour_weight_;  // as given
  Eigen::MatrixXd expression_;  // 3N x K, the fitted expressions' columns
  // The identity modes fitted (3N x K_id): the model's, or with symmetric_identity their
  // symmetric parts (held in symmetric_identity_modes_, empty otherwise).
  const Eigen::MatrixXd& identity_basis() const {
    return options_.symmetric_identity ? symmetric_identity_modes_ : model_.identity;
  }
  Eigen::MatrixXd symmetric_identity_modes_;
  std::vector<std::string> expression_names_;
  Eigen::VectorXd identity_;
  Eigen::VectorXd identity_mean_;  // mean + identity terms, 3N
  double contour_weight_estimate_ = std::nan("");
};

}  // namespace hemiface
