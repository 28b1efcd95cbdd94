#include "backends/asm/asm_tracker.h"

#include <cmath>
#include <filesystem>

#include "backends/asm/asm_fitter.h"
#include "backends/asm/asm_model.h"
#include "backends/common/model_tracking.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"

namespace hemiface {
namespace {

AsmFitOptions FitOptions(const AsmTrackerOptions& options) {
  AsmFitOptions fit;
  fit.max_iterations = options.max_iterations;
  fit.search_half_length = options.search_half_length;
  return fit;
}

class AsmTrackerImpl final : public Tracker {
 public:
  AsmTrackerImpl(const AsmTrackerOptions& options, AsmModel model)
      : options_(options),
        scheme_(LandmarkScheme::IBug68()),
        model_(std::move(model)),
        fit_options_(FitOptions(options)),
        model_sha256_(Sha256OfFile(options.model_path)),
        tracking_(scheme_, ModelTrackingOptions::For(model_, options.detector, options.verify_interval,
                                                     model_.distance_reference(), options.max_distance)) {
    if (options.init == "dlib") tracking_.StartFrom(CreateDlibTracker(options.init_dlib), "dlib");
  }

  TrackResult Track(const Frame& frame) override {
    return tracking_.Track(frame, [&](const cv::Mat& image, const Points& start, bool) {
      // The learnt search starts from the mean shape in the box the detector would give for
      // the start's landmarks, as it was trained: restarted from its own result frame after
      // frame, the small bias each pass of the cascade leaves (it grew the face by about half
      // in 200 frames of talking_face) would add up.
      const Points from = model_.regression() ? model_.box_relation().Place(model_.box_relation().Apply(start),
                                                                            model_.shape_model().mean())
                                              : start;
      const AsmFitResult fit = FitAsm(model_, image, from, fit_options_);
      return ModelFit{fit.shape, fit.distance};
    });
  }

  const LandmarkScheme& scheme() const override { return scheme_; }

  std::optional<std::string> SaveState() const override { return tracking_.SaveState(); }
  void RestoreState(const std::string& state) override { tracking_.RestoreState(state); }

  nlohmann::json Describe() const override {
    const AsmLevel& top = model_.levels()[0];
    nlohmann::json fitter = {{"kind", model_.regression() ? "regression" : "profiles"}};
    if (const RegressionSearch* r = model_.regression())
      fitter.update({{"stages", r->num_stages()},
                     {"training_samples", r->num_training_samples()},
                     {"lambda", r->options().lambda},
                     {"note", "a learnt cascade over gradient-orientation features moves the landmarks; the profiles only "
                              "score the result (max_iterations and search_half_length do not apply)"}});
    return {{"model_path", options_.model_path},
            {"model_sha256", model_sha256_},
            {"model",
             {{"training_images", model_.num_training_images()},
              {"shape_modes", model_.shape_model().num_modes()},
              {"levels", model_.levels().size()},
              {"reference_size", model_.crop_layout().reference_size()},
              {"profile_length", model_.profile_length()},
              {"training_distance_median", top.distance_median},
              {"training_distance_p95", top.distance_p95},
              {"box_relation_faces", model_.box_relation().faces}}},
            {"face", options_.detector.face},
            {"detect_upsample", options_.detector.upsample},
            {"detect_threshold", options_.detector.threshold},
            {"verify_interval", options_.verify_interval},
            {"max_distance", options_.max_distance},
            {"distance_reference", model_.distance_reference()},
            {"distance_limit", options_.max_distance * model_.distance_reference()},
            {"max_iterations", options_.max_iterations},
            {"search_half_length", options_.search_half_length},
            {"fitter", fitter},
            {"confidence",
             "min(1, distance_reference / distance); distance = mean Mahalanobis distance of the landmarks' profiles"},
            {"init", options_.init},
            {"init_tracker", tracking_.StartDescription()},
            {"run_counts", tracking_.RunCounts()}};
  }

 private:
  AsmTrackerOptions options_;
  LandmarkScheme scheme_;
  AsmModel model_;
  AsmFitOptions fit_options_;
  std::string model_sha256_;
  ModelTracking tracking_;
};

}  // namespace

bool AsmTrackerOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "asm: " + what;
    return false;
  };
  if (model_path.empty()) return fail("--model is required (an ASM trained with 'hemiface train --tracker asm')");
  if (verify_interval < 1) return fail("verify_interval must be >= 1, got " + std::to_string(verify_interval));
  if (!(max_distance > 0 && std::isfinite(max_distance))) return fail("max_distance must be > 0");
  if (!FitOptions(*this).Check(error)) return false;
  if (init != "box" && init != "dlib") return fail("--init must be box or dlib, not '" + init + "'");
  if (init == "dlib" && !init_dlib.Check(error)) return false;
  return detector.Check(error, "asm");
}

std::unique_ptr<Tracker> CreateAsmTracker(const AsmTrackerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (!std::filesystem::is_regular_file(options.model_path))
    throw Error(ErrorKind::kModel, "ASM model '" + options.model_path + "' does not exist (train one with 'hemiface train --tracker asm')");
  return std::make_unique<AsmTrackerImpl>(options, AsmModel::Load(options.model_path, "ibug68"));
}

}  // namespace hemiface
