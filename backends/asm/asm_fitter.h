#pragma once
// Fitting an AsmModel to an image (Cootes & Taylor's ASM search), coarse level to fine,
// from an estimate of the landmarks.
//
// At each level, each iteration: every landmark's derivative profile is sampled along its
// contour normal over +-(k + m) px; the landmark moves to the offset in -m..m whose profile
// has the smallest Mahalanobis distance D(o) to its model -- or, with a temperature T > 0
// (the default), to the mean of the offsets weighted by exp(-(D(o) - min D) / T), which
// measured steadier (below) -- and the moved shape is then replaced by the
// nearest plausible one (ShapeModel::Constrain: similarity pose, parameters within +-3 SD).
// A level ends when no landmark of the constrained shape moves more than `tolerance` px or
// after `max_iterations`; the shape is then doubled into the next finer level.
// A model trained with the regression search (AsmModel::regression()) is instead fitted by
// its cascade (regression_search.h), which these options do not touch, and its profiles only
// score the result.

#include "backends/asm/asm_model.h"

namespace hemiface {

// Measured on faces68 (generic model, fit from the true shapes of 318 held-out faces, NME
// after the fit; bench/generic_models_bench): argmin 0.059, T = 3: 0.051 (profiles of 17,
// m = 2); person-specific on talking_face against dlib: 0.0196 and 0.0182.
struct AsmFitOptions {
  int search_half_length = 2;  // m: candidate offsets -m..m px (of the level) per iteration
  int max_iterations = 8;      // per level
  double tolerance = 0.2;      // px of the level's crop
  double offset_temperature = 3;  // T above; 0: move to the best offset

  bool Check(std::string* error) const;
};

struct AsmFitResult {
  Points shape;           // image coordinates
  // Profile fit quality: the mean, over landmarks, of the Mahalanobis distance of the
  // profile at the fitted shape to its model at the finest level (compare with the model's
  // training distances; lower is better).
  double distance = 0;
  int iterations = 0;     // over all levels (the regression search: its stages)
  // The regression search: RMS over landmarks of its last stage's update, canvas px (compare
  // with RegressionSearch::last_update_p95()); 0 for the profile search.
  double last_update = 0;
};

// Thread safe: keeps no state. Throws nothing for any image; an empty image is a
// programmer error (asserted).
AsmFitResult FitAsm(const AsmModel& model, const cv::Mat& image, const Points& estimate,
                    const AsmFitOptions& options = AsmFitOptions());

}  // namespace hemiface
