#include "backends/aam/aam_tracker.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "backends/aam/aam_fitter.h"
#include "backends/aam/aam_model.h"
#include "backends/common/track_checks.h"
#include "framework/errors.h"
#include "framework/file_hash.h"

namespace hemiface {
namespace {

class AamTrackerImpl final : public Tracker {
 public:
  explicit AamTrackerImpl(const AamTrackerOptions& options)
      : options_(options),
        scheme_(LandmarkScheme::IBug68()),
        detector_(options.detector),
        confirmation_(options.verify_interval, scheme_.normalisation_a, scheme_.normalisation_b) {
    if (!std::filesystem::is_regular_file(options.model_path))
      throw Error(ErrorKind::kModel, "AAM model '" + options.model_path + "' does not exist (train one with 'hemiface train --tracker aam')");
    model_ = std::make_unique<AamModel>(AamModel::Load(options.model_path, scheme_.name));
    AamFitOptions fit;
    fit.max_iterations = options.max_iterations;
    fitter_ = CreateAamFitter(options.fitter, *model_, fit);
    model_sha256_ = Sha256OfFile(options.model_path);
    residual_limit_ = options.max_residual * model_->levels()[0].residual_p95;
  }

  TrackResult Track(const Frame& frame) override {
    TrackResult result;
    if (frame.image.empty() || frame.image.type() != CV_8UC3) {
      tracking_ = false;
      result.message = "no image to track";
      return result;
    }
    std::string lost;
    if (tracking_ && !frame.starts_sequence) {
      const AamFitResult fit = fitter_->Fit(frame.image, previous_);
      lost = Check(fit, frame.image);
      if (lost.empty())
        lost = confirmation_.Check(frame.image, fit.shape, model_->box_relation().Apply(fit.shape), &detector_);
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
    const Points start = model_->box_relation().Place(box, model_->shape_model().mean());
    AamFitResult fit = fitter_->Fit(frame.image, start);
    fit = fitter_->Fit(frame.image, fit.shape);
    if (!std::isfinite(fit.residual) || fit.residual > residual_limit_) {
      ++counts_.fits_rejected;
      result.message = "face detected but the model did not fit (residual above the loss limit)";
      return result;
    }
    confirmation_.Start(frame.image, fit.shape);
    return Succeed(fit);
  }

  const LandmarkScheme& scheme() const override { return scheme_; }

  nlohmann::json Describe() const override {
    const AamLevel& top = model_->levels()[0];
    return {{"model_path", options_.model_path},
            {"model_sha256", model_sha256_},
            {"model",
             {{"training_images", model_->num_training_images()},
              {"shape_modes", model_->shape_model().num_modes()},
              {"levels", model_->levels().size()},
              {"reference_size", model_->reference_size()},
              {"texture_pixels", top.num_pixels()},
              {"texture_modes", top.texture_modes.cols()},
              {"combined_modes", top.combined_modes.cols()},
              {"training_residual_median", top.residual_median},
              {"training_residual_p95", top.residual_p95},
              {"box_relation_faces", model_->box_relation().faces}}},
            {"fitter", options_.fitter},
            {"face", options_.detector.face},
            {"detect_upsample", options_.detector.upsample},
            {"detect_threshold", options_.detector.threshold},
            {"verify_interval", options_.verify_interval},
            {"max_residual", options_.max_residual},
            {"residual_limit", residual_limit_},
            {"max_iterations", options_.max_iterations},
            {"confidence", "min(1, training residual p95 / residual); residual = mean |texture - model texture|"},
            {"run_counts",
             {{"full_frame_detections", counts_.full_detections},
              {"verifications", confirmation_.counts().verifications},
              {"verifications_failed", confirmation_.counts().verifications_failed},
              {"appearance_changes", confirmation_.counts().appearance_changes},
              {"losses", counts_.losses},
              {"fits_rejected", counts_.fits_rejected}}}};
  }

 private:
  std::string Check(const AamFitResult& fit, const cv::Mat& image) const {
    if (!std::isfinite(fit.residual) || fit.residual > residual_limit_) return "lost track: the model no longer fits";
    return ImplausibleTrack(fit.shape, previous_, image.size());
  }

  TrackResult Succeed(const AamFitResult& fit) {
    TrackResult result;
    result.success = true;
    result.confidence = std::min(1.0, model_->levels()[0].residual_p95 / std::max(fit.residual, 1e-12));
    previous_ = fit.shape;
    result.landmarks = Landmarks::AllVisible(fit.shape);
    tracking_ = true;
    return result;
  }

  AamTrackerOptions options_;
  LandmarkScheme scheme_;
  FaceDetector detector_;
  std::unique_ptr<AamModel> model_;
  std::unique_ptr<AamFitter> fitter_;
  std::string model_sha256_;
  double residual_limit_ = 0;

  bool tracking_ = false;
  Points previous_;
  FaceConfirmation confirmation_;
  struct {
    int64_t full_detections = 0, losses = 0, fits_rejected = 0;
  } counts_;
};

}  // namespace

bool AamTrackerOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "aam: " + what;
    return false;
  };
  if (model_path.empty()) return fail("--model is required (an AAM trained with 'hemiface train --tracker aam')");
  if (fitter != "project-out" && fitter != "regression")
    return fail("fitter must be project-out or regression; got '" + fitter + "'");
  if (verify_interval < 1) return fail("verify_interval must be >= 1, got " + std::to_string(verify_interval));
  if (!(max_residual > 0 && std::isfinite(max_residual))) return fail("max_residual must be > 0");
  if (max_iterations < 1 || max_iterations > 1000) return fail("max_iterations must be in [1, 1000]");
  return detector.Check(error, "aam");
}

std::unique_ptr<Tracker> CreateAamTracker(const AamTrackerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  return std::make_unique<AamTrackerImpl>(options);
}

}  // namespace hemiface
