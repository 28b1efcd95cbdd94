#include "framework/pose/head_pose_stage.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "framework/stats/descriptive.h"
#include "framework/util/binary_io.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class PoseColumnsImpl final : public Measure {
 public:
  PoseColumnsImpl(bool write_3d, int num_points) : write_3d_(write_3d), num_points_(num_points) {}

  std::vector<std::string> ColumnNames() const override {
    std::vector<std::string> names = {"pose_success", "pose_Tx", "pose_Ty", "pose_Tz", "pose_Rx", "pose_Ry", "pose_Rz", "pose_residual"};
    if (write_3d_)
      for (const char* axis : {"X_", "Y_", "Z_"})
        for (int i = 0; i < num_points_; ++i) names.push_back(axis + std::to_string(i));
    return names;
  }

  MeasureResult Compute(const Frame&, const TrackResult& track) override {
    MeasureResult result;
    if (!track.success || !track.pose) {
      result.message = track.success ? "no pose" : "no landmarks";
      return result;
    }
    const HeadPose& pose = *track.pose;
    result.valid = true;
    result.values.assign(ColumnNames().size(), kNaN);
    result.values[0] = pose.success ? 1 : 0;
    if (!pose.success) return result;
    for (int k = 0; k < 3; ++k) {
      result.values[1 + static_cast<size_t>(k)] = pose.translation_mm(k);
      result.values[4 + static_cast<size_t>(k)] = pose.euler(k);
    }
    result.values[7] = pose.residual;
    if (write_3d_)
      for (int axis = 0; axis < 3; ++axis)
        for (int i = 0; i < num_points_; ++i)
          result.values[8 + static_cast<size_t>(axis * num_points_ + i)] = pose.points_mm(i, axis);
    return result;
  }

  nlohmann::json Describe() const override { return {{"write_3d", write_3d_}}; }

 private:
  bool write_3d_;
  int num_points_;
};

}  // namespace

bool HeadPoseStageOptions::Check(const FaceModel3d& model, std::string* error) const {
  if (!fit.Check(model, error)) return false;
  auto fail = [&](const std::string& what) {
    if (error) *error = "pose: " + what;
    return false;
  };
  if (!(focal_length_px >= 0 && std::isfinite(focal_length_px))) return fail("the focal length must be > 0 pixels");
  if (!(max_yaw_deg > 0 && max_yaw_deg <= 90)) return fail("the yaw limit must be in (0, 90] degrees");
  if (turn_calibration != "all" && turn_calibration != "jaw" && turn_calibration != "none")
    return fail("the turn calibration must be all, jaw or none, not '" + turn_calibration + "'");
  if (!(turn_calibration_prior_rad2 > 0 && std::isfinite(turn_calibration_prior_rad2)))
    return fail("the turn calibration's prior must be > 0 rad^2");
  if (!(turn_calibration_max_expression > 0)) return fail("the turn calibration's expression limit must be > 0");
  if (identity_frames < 1 || identity_frames > 1000) return fail("identity_frames must be in [1, 1000]");
  if (tracker_bias && tracker_bias->per_radian.rows() != model.num_points)
    return fail("the tracker bias '" + tracker_bias->name + "' has " + std::to_string(tracker_bias->per_radian.rows()) +
                " points, the 3-D model " + std::to_string(model.num_points));
  return true;
}

HeadPoseStage::HeadPoseStage(const FaceModel3d& model, const HeadPoseStageOptions& options, int width, int height)
    : model_(model), options_(options), fitter_(model, options.fit) {
  std::string error;
  if (!options.Check(model, &error)) throw Error(ErrorKind::kUsage, error);
  if (width <= 0 || height <= 0)
    throw Error(ErrorKind::kUsage,
                "the pose step needs the image size, and this input has no images: give --image-size WIDTHxHEIGHT, or "
                "--pose-correction none");
  camera_ = Camera::ForImage(width, height, options.focal_length_px);
  if (options.turn_calibration == "all")
    for (int i = 0; i < model.num_points; ++i) turn_points_.push_back(i);
  if (options.turn_calibration == "jaw" && model.num_points == 68)
    for (int i = 0; i <= 16; ++i) turn_points_.push_back(i);
  const std::vector<std::string>& expressions = fitter_.expression_names();
  for (size_t k = 0; k < expressions.size(); ++k) {
    const std::string& e = expressions[k];
    if (e.size() > 2 && (e.compare(e.size() - 2, 2, "_L") == 0 || e.compare(e.size() - 2, 2, "_R") == 0))
      one_sided_.push_back(static_cast<Eigen::Index>(k));
  }
  turn_sum_ = Points::Zero(static_cast<Eigen::Index>(turn_points_.size()), 2);
  turn_sum_yaw_x_ = turn_sum_;
}

void HeadPoseStage::CalibrateTurn(int64_t frame_index, HeadPose* pose) {
  if (turn_points_.empty()) return;
  Points& f = pose->frontal;
  const Eigen::RowVector2d centre = 0.5 * (f.row(model_.normalisation_a) + f.row(model_.normalisation_b));
  const double iod = (f.row(model_.normalisation_a) - f.row(model_.normalisation_b)).norm();
  if (!(iod > 0)) return;
  const double yaw = pose->euler.y();
  double one_sided = 0;
  for (Eigen::Index k : one_sided_)
    if (k < pose->expression.size()) one_sided = std::max(one_sided, pose->expression(k));
  const bool add = frame_index > turn_last_frame_ && one_sided < options_.turn_calibration_max_expression;
  if (frame_index > turn_last_frame_) turn_last_frame_ = frame_index;
  if (add) {
    ++turn_frames_;
    turn_sum_yaw_ += yaw;
    turn_sum_yaw2_ += yaw * yaw;
    for (size_t k = 0; k < turn_points_.size(); ++k) {
      const Eigen::RowVector2d x = (f.row(turn_points_[k]) - centre) / iod;
      turn_sum_.row(static_cast<Eigen::Index>(k)) += x;
      turn_sum_yaw_x_.row(static_cast<Eigen::Index>(k)) += yaw * x;
    }
  }
  const Points slopes = TurnSlopes();
  pose->turn_per_radian = Points::Zero(f.rows(), 2);
  for (Eigen::Index k = 0; k < slopes.rows(); ++k) pose->turn_per_radian.row(turn_points_[static_cast<size_t>(k)]) = slopes.row(k);
  f -= (yaw * iod) * pose->turn_per_radian;
}

void HeadPoseStage::ResetTurnCalibration() {
  turn_frames_ = 0;
  turn_sum_yaw_ = turn_sum_yaw2_ = 0;
  turn_sum_.setZero();
  turn_sum_yaw_x_.setZero();
}

Points HeadPoseStage::TurnSlopes() const {
  if (turn_frames_ == 0) return Points();
  const double n = static_cast<double>(turn_frames_);
  return (turn_sum_yaw_x_ - turn_sum_ * (turn_sum_yaw_ / n)) / (TurnYawSquares() + options_.turn_calibration_prior_rad2);
}

double HeadPoseStage::TurnYawSquares() const {
  if (turn_frames_ == 0) return 0;
  return std::max(0.0, turn_sum_yaw2_ - turn_sum_yaw_ * turn_sum_yaw_ / static_cast<double>(turn_frames_));
}

int HeadPoseStage::FitIdentity(const std::vector<Landmarks>& frames) {
  std::vector<Landmarks> chosen;
  const size_t n = frames.size(), wanted = static_cast<size_t>(options_.identity_frames);
  if (n <= wanted) {
    chosen = frames;
  } else {
    for (size_t k = 0; k < wanted; ++k) chosen.push_back(frames[k * (n - 1) / (wanted - 1 > 0 ? wanted - 1 : 1)]);
  }
  identity_frames_given_ = static_cast<int>(chosen.size());
  identity_frames_used_ = fitter_.FitIdentity(chosen, camera_);
  return identity_frames_used_;
}

HeadPose HeadPoseStage::Fit(const Landmarks& landmarks, const Camera& camera, PoseFitState* state) const {
  HeadPose pose = fitter_.Fit(landmarks, camera, state);
  if (pose.success && options_.tracker_bias) options_.tracker_bias->Remove(pose.euler.y(), &pose.frontal);
  return pose;
}

HeadPose HeadPoseStage::FitOne(const Landmarks& landmarks) const {
  PoseFitState state;
  return Fit(landmarks, camera_, &state);
}

HeadPose HeadPoseStage::FitAsInSequence(const std::vector<const Landmarks*>& frames) const {
  PoseFitState state;
  HeadPose pose;
  for (const Landmarks* landmarks : frames) {
    pose = HeadPose();
    if (!landmarks) {
      state.valid = false;
      pose.message = "no landmarks";
      continue;
    }
    pose = Fit(*landmarks, camera_, &state);
  }
  return pose;
}

void HeadPoseStage::Process(const Frame& frame, TrackResult* track) { Run(frame, track, true); }

void HeadPoseStage::Replay(const Frame& frame, TrackResult* track) { Run(frame, track, false); }

void HeadPoseStage::Run(const Frame& frame, TrackResult* track, bool count) {
  track->pose.reset();
  if (!track->success) {
    state_.valid = false;
    return;
  }
  if (frame.starts_sequence) {
    state_.valid = false;
    // A new sequence (the first frame; each photo of --stills): the turn calibration starts
    // again, since its slopes are one face's. Not for a resumed run's warm-up, whose first
    // frame starts a sequence but was added already (Replay).
    if (frame.index > turn_last_frame_) ResetTurnCalibration();
  }
  const Camera camera =
      frame.image.empty() ? camera_ : Camera::ForImage(frame.image.cols, frame.image.rows, options_.focal_length_px);
  HeadPose pose = Fit(track->landmarks, camera, &state_);
  if (!pose.success) {
    if (count) {
      ++failed_;
      ++failure_reasons_[pose.message];
    }
  } else {
    if (count) ++fitted_;
    if (count && track->reported_pose)
      for (int k = 0; k < 3; ++k) {
        fitted_angles_[k].push_back(pose.euler(k) * kDegPerRad);
        reported_angles_[k].push_back(track->reported_pose->euler(k) * kDegPerRad);
      }
    const double yaw = std::abs(pose.euler.y()) * kDegPerRad;
    if (yaw > options_.max_yaw_deg) {
      char text[96];
      std::snprintf(text, sizeof(text), "head turned %.0f deg, limit %g deg", yaw, options_.max_yaw_deg);
      pose.excluded = true;
      pose.message = text;
      if (count) ++excluded_;
    } else {
      CalibrateTurn(frame.index, &pose);
    }
  }
  track->pose = std::move(pose);
}

nlohmann::json HeadPoseStage::Describe() const {
  std::vector<double> identity(fitter_.identity().data(), fitter_.identity().data() + fitter_.identity().size());
  const HeadPoseFitOptions& f = options_.fit;
  return {{"model", model_.name},
          {"camera", {{"fx", camera_.fx}, {"fy", camera_.fy}, {"cx", camera_.cx}, {"cy", camera_.cy},
                      {"focal_length", options_.focal_length_px > 0 ? "--focal-length" : "default: 500 * width / 640"}}},
          {"max_yaw_deg", options_.max_yaw_deg},
          {"tracker_bias", options_.tracker_bias ? nlohmann::json({{"name", options_.tracker_bias->name},
                                                                   {"tracker", options_.tracker_bias->tracker},
                                                                   {"model_sha256", options_.tracker_bias->model_sha256},
                                                                   {"faces", options_.tracker_bias->faces}})
                                                 : nlohmann::json("none")},
          {"turn_calibration", turn_points_.empty() ? nlohmann::json("none")
                                                     : nlohmann::json({{"points", options_.turn_calibration},
                                                                       {"rule", "each frontal point's slope on pose_Ry over the video's "
                                                                                "fitted frames so far, removed"},
                                                                       {"prior_rad2", options_.turn_calibration_prior_rad2},
                                                                       {"max_one_sided_expression", options_.turn_calibration_max_expression}})},
          {"identity", {{"weights", identity}, {"frames_given", identity_frames_given_}, {"frames_used", identity_frames_used_}}},
          {"fit", {{"identity_modes", f.identity_modes}, {"identity_prior_per_frame", f.identity_prior_per_frame},
                   {"symmetric_identity", f.symmetric_identity},
                   {"noise_mm", f.noise_mm}, {"expression_sd", f.expression_sd},
                   {"expressions", fitter_.expression_names()}, {"contour_weight", fitter_.options().contour_weight},
                   {"identity_contour_weight", fitter_.options().identity_contour_weight},
                   {"contour_weight_estimate", std::isfinite(fitter_.contour_weight_estimate())
                                                   ? nlohmann::json(fitter_.contour_weight_estimate())
                                                   : nlohmann::json(nullptr)},
                   {"contour_weight_rule", f.estimate_contour_weight
                                               ? "the jaw's inverse-variance weight from the identity frames' residuals, "
                                                 "within contour_weight_bounds"
                                               : "fixed"},
                   {"contour_weight_bounds", {f.contour_weight, f.max_contour_weight}},
                   {"max_iterations", f.max_iterations}, {"max_residual", f.max_residual}}},
          {"angles", "pose_Rx, pose_Ry, pose_Rz: R = Rx Ry Rz relative to the camera ray through the face; Ry > 0: the "
                     "subject turns to their own right"}};
}

nlohmann::json HeadPoseStage::RunCounts() const {
  char reason[80];
  std::snprintf(reason, sizeof(reason), "head turned beyond the yaw limit (%g deg)", options_.max_yaw_deg);
  nlohmann::json counts = {{"fitted", fitted_}, {"excluded", excluded_}, {"failed", failed_},
                           {"failure_reasons", failure_reasons_}, {"excluded_reason", reason}};
  if (!turn_points_.empty()) {
    // The slopes the last frame was corrected with (over the inter-ocular distance per radian).
    const double n = static_cast<double>(turn_frames_);
    const Points slope = TurnSlopes();
    nlohmann::json slopes = nlohmann::json::array();
    for (Eigen::Index k = 0; k < slope.rows(); ++k) slopes.push_back({slope(k, 0), slope(k, 1)});
    counts["turn_calibration"] = {{"frames", turn_frames_},
                                 {"yaw_sd_deg", n > 1 ? std::sqrt(TurnYawSquares() / n) * kDegPerRad : 0.0},
                                 {"slopes_per_radian", slopes}};
  }
  if (!fitted_angles_[0].empty()) {
    nlohmann::json agreement = {{"frames", fitted_angles_[0].size()},
                                {"what", "the fitted pose against the pose the landmark file reports, frames with both"}};
    const char* names[3] = {"pose_Rx", "pose_Ry", "pose_Rz"};
    for (int k = 0; k < 3; ++k) {
      double sum = 0;
      for (size_t i = 0; i < fitted_angles_[k].size(); ++i) sum += std::abs(fitted_angles_[k][i] - reported_angles_[k][i]);
      const double r = PearsonCorrelation(fitted_angles_[k], reported_angles_[k]);
      agreement[names[k]] = {{"mean_abs_difference_deg", sum / static_cast<double>(fitted_angles_[k].size())},
                             {"pearson", std::isfinite(r) ? nlohmann::json(r) : nlohmann::json()}};
    }
    counts["reported_pose"] = agreement;
  }
  return counts;
}

std::unique_ptr<Measure> CreatePoseColumns(bool write_3d, int num_points) {
  return std::make_unique<PoseColumnsImpl>(write_3d, num_points);
}

std::string HeadPoseStage::SaveState() const {
  std::ostringstream bytes;
  BinaryWriter out(bytes, "pose step state");
  out.Matrix(state_.camera_from_head);
  out.Matrix(state_.translation);
  out.Matrix(state_.expression);
  out.Value<uint8_t>(state_.valid ? 1 : 0);
  out.Value(turn_frames_);
  out.Value(turn_last_frame_);
  out.Value(turn_sum_yaw_);
  out.Value(turn_sum_yaw2_);
  out.Matrix(turn_sum_);
  out.Matrix(turn_sum_yaw_x_);
  out.Value(fitted_);
  out.Value(excluded_);
  out.Value(failed_);
  out.Counts(failure_reasons_);
  for (int k = 0; k < 3; ++k) {
    out.Matrix(Eigen::Map<const Eigen::VectorXd>(fitted_angles_[k].data(), static_cast<Eigen::Index>(fitted_angles_[k].size())));
    out.Matrix(Eigen::Map<const Eigen::VectorXd>(reported_angles_[k].data(), static_cast<Eigen::Index>(reported_angles_[k].size())));
  }
  return bytes.str();
}

void HeadPoseStage::RestoreState(const std::string& state) {
  std::istringstream bytes(state);
  BinaryReader in(bytes, "pose step state", ErrorKind::kData);
  PoseFitState fit;
  fit.camera_from_head = in.Matrix<double>("rotation", 3, 3);
  fit.translation = in.Matrix<double>("translation", 3, 1);
  fit.expression = in.Matrix<double>("expression", -1, 1);
  fit.valid = in.Value<uint8_t>("valid") != 0;
  const int64_t turn_frames = in.Value<int64_t>("turn frames"), turn_last_frame = in.Value<int64_t>("turn's last frame");
  const double sum_yaw = in.Value<double>("turn yaw sum"), sum_yaw2 = in.Value<double>("turn yaw^2 sum");
  const auto points = static_cast<int64_t>(turn_points_.size());
  Points sum = in.Matrix<double>("turn sums", points, 2), sum_yaw_x = in.Matrix<double>("turn yaw sums", points, 2);
  const int64_t fitted = in.Value<int64_t>("fitted"), excluded = in.Value<int64_t>("excluded"), failed = in.Value<int64_t>("failed");
  std::map<std::string, int64_t> failure_reasons = in.Counts("failure reasons", 1 << 20);
  std::vector<double> angles[2][3];
  for (int k = 0; k < 3; ++k)
    for (int which = 0; which < 2; ++which) {
      const Eigen::VectorXd v = in.Matrix<double>("angles", -1, 1);
      angles[which][k].assign(v.data(), v.data() + v.size());
    }
  in.Finish();
  state_ = std::move(fit);
  turn_frames_ = turn_frames;
  turn_last_frame_ = turn_last_frame;
  turn_sum_yaw_ = sum_yaw;
  turn_sum_yaw2_ = sum_yaw2;
  turn_sum_ = std::move(sum);
  turn_sum_yaw_x_ = std::move(sum_yaw_x);
  fitted_ = fitted;
  excluded_ = excluded;
  failed_ = failed;
  failure_reasons_ = std::move(failure_reasons);
  for (int k = 0; k < 3; ++k) {
    fitted_angles_[k] = std::move(angles[0][k]);
    reported_angles_[k] = std::move(angles[1][k]);
  }
}

}  // namespace hemiface
