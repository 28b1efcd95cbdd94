#pragma once
// Fitting an AamModel to an image, coarse level to fine, from an estimate of the landmarks.
//
// Three fitters:
//   * "project-out": project-out inverse compositional (Matthews & Baker 2004). Steepest
//     descent images of the mean texture, with the texture modes projected out, are
//     precomputed per level over a basis of 4 similarity and the shape modes; each iteration
//     costs one texture sample and one (parameters x pixels) product. The warp update is
//     composed through the current piecewise-affine warp (each vertex mapped through its
//     triangles' affine maps, averaged), then the shape is constrained by the shape model.
//   * "alternating": alternating inverse compositional (Papandreou & Maragos 2008;
//     Tzimiropoulos & Pantic 2013, as Antonakos et al. 2015 fit HOG/IGO AAMs): each
//     iteration first projects the current texture on the texture modes (the appearance c),
//     then takes project-out's step with the steepest-descent images of the template
//     mean + appearance instead of the mean alone (recomputed every iteration: slower, but
//     the linearisation follows the face being fitted).
//   * "regression": the basic AAM search (Cootes, Edwards & Taylor 1998). The combined
//     parameters and the pose are updated by a linear map of the texture difference learnt
//     at training by perturbing training faces, with steps 1, 0.5, 0.25 of the prediction
//     tried in turn until one lowers the texture error; a level ends when none does.
//
// Both report the same residual: the mean absolute difference between the normalised
// texture under the fitted shape and its projection on the texture model (the L1 norm of the
// report's "frame minus model image", per pixel), at the finest level.

#include <memory>
#include <string>

#include "backends/aam/aam_model.h"

namespace hemiface {

struct AamFitOptions {
  int max_iterations = 20;   // per level
  double tolerance = 0.05;   // px of the level's crop: a step moving no vertex further stops the level
  // project-out: weight of the Gaussian shape prior (0: none, 1: the model's variances
  // against the training texture residual).
  double shape_prior = 1.0;

  bool Check(std::string* error) const;
};

struct AamFitResult {
  Points shape;          // image coordinates
  double residual = 0;   // see above; compare with the model's training residuals
  int iterations = 0;    // over all levels
};

class AamFitter {
 public:
  AamFitter() = default;
  AamFitter(const AamFitter&) = delete;
  AamFitter& operator=(const AamFitter&) = delete;
  virtual ~AamFitter() = default;

  // Fits the face whose landmarks are about `estimate` (image coordinates) in `image` (BGR
  // or grey 8-bit). Thread safe (const): the fitter keeps no per-fit state.
  virtual AamFitResult Fit(const cv::Mat& image, const Points& estimate) const = 0;
  virtual std::string name() const = 0;
};

// The names accepted by CreateAamFitter.
inline const char* const kAamFitterNames[] = {"project-out", "alternating", "regression"};

// `model` must outlive the fitter. Throws Error(kUsage) for an unknown name or bad options,
// Error(kModel) for "regression" with a model trained without regression matrices.
std::unique_ptr<AamFitter> CreateAamFitter(const std::string& name, const AamModel& model,
                                           const AamFitOptions& options = AamFitOptions());

}  // namespace hemiface
