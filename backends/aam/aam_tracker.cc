#include "backends/aam/aam_tracker.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "backends/aam/aam_fitter.h"
#include "backends/aam/aam_model.h"
#include "backends/common/model_tracking.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"

namespace hemiface {
namespace {

class AamTrackerImpl final : public Tracker {
 public:
  AamTrackerImpl(const AamTrackerOptions& options, std::unique_ptr<AamModel> model)
      : options_(options),
        scheme_(LandmarkScheme::IBug68()),
        model_(std::move(model)),
        tracking_(scheme_, ModelTrackingOptions::For(*model_, options.detector, options.verify_interval,
                                                     model_->levels()[0].residual_p95, options.max_residual)) {
    AamFitOptions fit;
    fit.max_iterations = options.max_iterations;
    fitter_ = CreateAamFitter(options.fitter, *model_, fit);
    model_sha256_ = Sha256OfFile(options.model_path);
    if (options.init == "dlib") tracking_.StartFrom(CreateDlibTracker(options.init_dlib), "dlib");
  }

  TrackResult Track(const Frame& frame) override {
    return tracking_.Track(frame, [&](const cv::Mat& image, const Points& start, bool from_detection) {
      AamFitResult fit = fitter_->Fit(image, start);
      // From a detection, a second fit in a crop centred on the first's result.
      if (from_detection) fit = fitter_->Fit(image, fit.shape);
      return ModelFit{fit.shape, fit.residual};
    });
  }

  const LandmarkScheme& scheme() const override { return scheme_; }

  std::optional<std::string> SaveState() const override { return tracking_.SaveState(); }
  void RestoreState(const std::string& state) override { tracking_.RestoreState(state); }

  nlohmann::json Describe() const override {
    const AamLevel& top = model_->levels()[0];
    return {{"model_path", options_.model_path},
            {"model_sha256", model_sha256_},
            {"model",
             {{"training_images", model_->num_training_images()},
              {"shape_modes", model_->shape_model().num_modes()},
              {"levels", model_->levels().size()},
              {"reference_size", model_->reference_size()},
              {"features", model_->features()},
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
            {"residual_limit", options_.max_residual * top.residual_p95},
            {"max_iterations", options_.max_iterations},
            {"confidence", "min(1, training residual p95 / residual); residual = mean |texture - model texture|"},
            {"init", options_.init},
            {"init_tracker", tracking_.StartDescription()},
            {"run_counts", tracking_.RunCounts()}};
  }

 private:
  AamTrackerOptions options_;
  LandmarkScheme scheme_;
  std::unique_ptr<AamModel> model_;
  std::unique_ptr<AamFitter> fitter_;
  std::string model_sha256_;
  ModelTracking tracking_;
};

}  // namespace

bool AamTrackerOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "aam: " + what;
    return false;
  };
  if (model_path.empty()) return fail("--model is required (an AAM trained with 'hemiface train --tracker aam')");
  if (fitter != "project-out" && fitter != "alternating" && fitter != "regression")
    return fail("fitter must be project-out, alternating or regression; got '" + fitter + "'");
  if (verify_interval < 1) return fail("verify_interval must be >= 1, got " + std::to_string(verify_interval));
  if (!(max_residual > 0 && std::isfinite(max_residual))) return fail("max_residual must be > 0");
  if (max_iterations < 1 || max_iterations > 1000) return fail("max_iterations must be in [1, 1000]");
  if (init != "box" && init != "dlib") return fail("--init must be box or dlib, not '" + init + "'");
  if (init == "dlib" && !init_dlib.Check(error)) return false;
  return detector.Check(error, "aam");
}

std::unique_ptr<Tracker> CreateAamTracker(const AamTrackerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (!std::filesystem::is_regular_file(options.model_path))
    throw Error(ErrorKind::kModel, "AAM model '" + options.model_path + "' does not exist (train one with 'hemiface train --tracker aam')");
  return std::make_unique<AamTrackerImpl>(options, std::make_unique<AamModel>(AamModel::Load(options.model_path, "ibug68")));
}

}  // namespace hemiface
