#pragma once
// A learnt landmark search: a supervised-descent cascade (Xiong & De la Torre 2013, "SDM")
// over gradient-orientation features, the ASM's alternative to its grey-level profiles for
// models that must follow faces they were not trained on (issue 21; measured in
// bench/regression_search_bench and bench/generic_models_bench, docs/trackers.md).
//
// Stage s maps the features at the current shape to an update of the shape:
//   1. the similarity that takes the current shape onto the mean shape (RMS size
//      `canvas_scale` px, centred in a 200 x 200 canvas) warps the image into the canvas, so
//      the features see every face upright and at one size;
//   2. each landmark gets a histogram of gradient orientations (8 unsigned bins of 22.5
//      degrees, weighted by the gradient's magnitude, Sobel 3 x 3) in each of 3 x 3 cells of
//      `cell` px around it: 72 values, L2-normalised, clipped at 0.2 and renormalised (SIFT);
//   3. one linear map (68 x 72 values and a bias -> 136 coordinates), learnt by ridge
//      regression (`lambda`) on the training starts, gives the update in the canvas, which
//      the inverse similarity takes back to the image.
// Training starts, per training face: its detector box's start (the mean shape placed by the
// box relation), `box_samples - 1` more moved by 5% of the face's size, scaled by 5% and
// rotated by 5 degrees (sd), and `near_samples` starts at its true shape moved by 3%, 3% and
// 3 degrees, as the previous frame's landmarks start a tracker. Each stage learns from where
// the previous stages leave these starts.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "backends/common/face_detector.h"
#include "framework/geometry/landmarks.h"
#include "framework/util/binary_io.h"

namespace hemiface {

struct RegressionSearchOptions {
  int stages = 4;            // 1, 2, 3, 4 measured: 0.064, 0.047, 0.044, 0.044 mean NME from the box
  int box_samples = 4;       // starts per training face around its detector box
  int near_samples = 2;      // starts per training face near its true shape (tracking)
  double lambda = 50;        // ridge; measured after 3 stages: 10 -> 0.050, 50 -> 0.046, 200 -> 0.045
  int cell = 8;              // px of the canvas
  double canvas_scale = 40;  // RMS size of the mean shape in the canvas, px
  uint32_t seed = 20261217;  // of the training starts' draws
  // Each landmark's update learnt from its own 72 features (and the bias) alone, so that no
  // landmark's update depends on the others' (no shape prior; a training choice: the file
  // holds the map either way, and does not record it). Measured as a refinement of dlib's
  // landmarks, docs/asymmetric_model.md.
  bool local = false;

  bool Check(std::string* error) const;
};

class RegressionSearch {
 public:
  static constexpr int kCanvas = 200, kCells = 3, kBins = 8;

  struct Result {
    Points shape;              // image coordinates
    double last_update = 0;    // RMS over landmarks of the last stage's update, canvas px
  };

  // `images` 8-bit BGR or grey, `shapes` their landmarks, `detections` the detector's box
  // for each image (nullopt: the box the relation expects for its landmarks), `mean` the
  // shape model's mean (centred, unit RMS size). Throws Error(kUsage) for bad options,
  // Error(kData) for sizes that differ. `progress` (may be empty) hears one line per stage.
  static RegressionSearch Train(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                                const std::vector<std::optional<FaceBox>>& detections, const FaceBoxRelation& relation,
                                const Points& mean, const RegressionSearchOptions& options,
                                const std::function<void(const std::string&)>& progress = {});

  // A training start: the shape (image coordinates) a fit of image `image` starts from.
  struct Start {
    size_t image = 0;
    Points shape;
  };
  // The cascade trained from the given starts instead of the box and near starts that Train
  // draws (options.box_samples and near_samples unused): e.g. another tracker's landmarks, for a
  // cascade that refines them. Throws as Train, and Error(kData) for a start that names no
  // image or has another number of points than `mean`.
  static RegressionSearch TrainFromStarts(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                                          std::vector<Start> starts, const Points& mean,
                                          const RegressionSearchOptions& options,
                                          const std::function<void(const std::string&)>& progress = {});

  // The start of a face from its detector box (`detection`, or when none the box `relation`
  // expects for its landmarks `truth`): `mean` placed in it.
  static Points BoxStart(const std::optional<FaceBox>& detection, const Points& truth, const FaceBoxRelation& relation,
                         const Points& mean);
  // `count` starts near `truth` as training draws them (moved by 3% of its size, scaled by 3%,
  // rotated by 3 degrees, sd).
  static std::vector<Points> NearStarts(const Points& truth, int count, std::mt19937* rng);

  // The cascade's first `max_stages` stages (all: -1) from `start` (image coordinates).
  // Thread safe.
  Result Fit(const cv::Mat& image, const Points& start, int max_stages = -1) const;

  int num_stages() const { return static_cast<int>(stages_.size()); }
  int num_features() const { return num_points_ * kCells * kCells * kBins + 1; }
  const RegressionSearchOptions& options() const { return options_; }
  int num_training_samples() const { return training_samples_; }
  // Median and 95th percentile of the last stage's update over the training samples.
  double last_update_median() const { return last_update_median_; }
  double last_update_p95() const { return last_update_p95_; }

  void Save(BinaryWriter* writer) const;
  // For a model of `points` landmarks whose mean shape is `mean`; Error(kModel) on bad values.
  static RegressionSearch Load(BinaryReader* reader, const Points& mean);

 private:
  RegressionSearchOptions options_;
  int num_points_ = 0;
  Points target_;                        // the mean shape in the canvas
  std::vector<Eigen::MatrixXf> stages_;  // per stage: num_features() x 2 * num_points
  int training_samples_ = 0;
  double last_update_median_ = 0, last_update_p95_ = 0;
};

}  // namespace hemiface
