#include "backends/common/model_tracking.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hemiface {

ModelTracking::ModelTracking(const LandmarkScheme& scheme, const ModelTrackingOptions& options)
    : options_(options),
      detector_(options.detector),
      confirmation_(options.verify_interval, scheme.normalisation_a, scheme.normalisation_b) {}

TrackResult ModelTracking::Track(const Frame& frame, const FitFunction& fit_model) {
  TrackResult result;
  if (frame.image.empty() || frame.image.type() != CV_8UC3) {
    tracking_ = false;
    result.message = "no image to track";
    return result;
  }
  if (start_) return TrackFromStart(frame, fit_model);
  std::string lost;
  if (tracking_ && !frame.starts_sequence) {
    const ModelFit fit = fit_model(frame.image, previous_, false);
    if (TooLarge(fit)) {
      lost = "lost track: the model no longer fits";
    } else {
      lost = ImplausibleTrack(fit.shape, previous_, frame.image.size());
    }
    if (lost.empty())
      lost = confirmation_.Check(frame.image, fit.shape, options_.box_relation.Apply(fit.shape), &detector_);
    if (lost.empty()) return Succeed(fit);
    ++counts_.losses;
  }
  tracking_ = false;
  FaceBox box;
  ++counts_.full_detections;
  if (!detector_.Detect(frame.image, &box)) {
    result.message = lost.empty() ? "no face detected" : "no face detected (" + lost + ")";
    return result;
  }
  const ModelFit fit = fit_model(frame.image, options_.box_relation.Place(box, options_.unit_mean), true);
  if (TooLarge(fit)) {
    ++counts_.fits_rejected;
    result.message = "face detected but the model did not fit (error above the loss limit)";
    return result;
  }
  confirmation_.Start(frame.image, fit.shape);
  return Succeed(fit);
}

bool ModelTracking::TooLarge(const ModelFit& fit) const { return !std::isfinite(fit.error) || fit.error > options_.error_limit; }

void ModelTracking::StartFrom(std::unique_ptr<Tracker> start, const std::string& name) {
  start_ = std::move(start);
  start_name_ = name;
}

nlohmann::json ModelTracking::StartDescription() const { return start_ ? start_->Describe() : nlohmann::json(); }

TrackResult ModelTracking::TrackFromStart(const Frame& frame, const FitFunction& fit_model) {
  TrackResult start = start_->Track(frame);
  if (!start.success) {
    ++counts_.starts_failed;
    TrackResult result;
    result.message = start_name_ + " start: " + start.message;
    return result;
  }
  ++counts_.starts;
  const ModelFit fit = fit_model(frame.image, start.landmarks.points, false);
  if (TooLarge(fit)) {
    ++counts_.fits_rejected;
    TrackResult result;
    result.message = "the model did not fit from " + start_name_ + "'s landmarks (error above the loss limit)";
    return result;
  }
  return Succeed(fit);
}

TrackResult ModelTracking::Succeed(const ModelFit& fit) {
  TrackResult result;
  result.success = true;
  result.confidence = std::min(1.0, options_.error_reference / std::max(fit.error, 1e-12));
  previous_ = fit.shape;
  result.landmarks = Landmarks::AllVisible(fit.shape);
  tracking_ = true;
  return result;
}

nlohmann::json ModelTracking::RunCounts() const {
  if (start_)
    return {{"starts_from_" + start_name_, counts_.starts},
            {start_name_ + "_failed", counts_.starts_failed},
            {"fits_rejected", counts_.fits_rejected}};
  return {{"full_frame_detections", counts_.full_detections},
          {"detections_with_several_faces", detector_.detections_with_several_faces()},
          {"verifications", confirmation_.counts().verifications},
          {"verifications_failed", confirmation_.counts().verifications_failed},
          {"appearance_changes", confirmation_.counts().appearance_changes},
          {"losses", counts_.losses},
          {"fits_rejected", counts_.fits_rejected}};
}

std::optional<std::string> ModelTracking::SaveState() const {
  std::optional<std::string> start;
  if (start_ && !(start = start_->SaveState())) return std::nullopt;
  std::ostringstream bytes;
  BinaryWriter out(bytes, "model tracking state");
  out.Value<uint8_t>(tracking_ ? 1 : 0);
  out.Matrix(previous_);
  confirmation_.SaveState(&out);
  detector_.SaveState(&out);
  out.Value(counts_);
  out.String(start.value_or(""));
  return bytes.str();
}

void ModelTracking::RestoreState(const std::string& state) {
  std::istringstream bytes(state);
  BinaryReader in(bytes, "model tracking state", ErrorKind::kData);
  tracking_ = in.Value<uint8_t>("tracking") != 0;
  previous_ = in.Matrix<double>("previous landmarks", -1, 2);
  confirmation_.RestoreState(&in);
  detector_.RestoreState(&in);
  counts_ = in.Value<decltype(counts_)>("counts");
  const std::string start = in.String("start tracker state", 1 << 24);
  if (start_) start_->RestoreState(start);
  in.Finish();
}

}  // namespace hemiface
