#pragma once
// The 2-D validation phantom: one real face photo warped piecewise-affinely by its landmarks
// into the expressions of a phantom script (framework/phantom/phantom_script.h), whose asymmetry is
// known because it is injected.
//
// Displacement model (iBUG 68 points, relative to the neutral landmarks): see
// PhantomDisplacement. Lengths are in units of the neutral inter-ocular distance
// IOD = |p45 - p36| along the face's own axes (`across` = from p36 to p45, the direction of
// the subject's left; `up` = perpendicular to it, towards the brows), so a tilted photo
// gets the same expressions as an upright one.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"
#include "framework/geometry/piecewise_affine.h"
#include "framework/phantom/phantom_script.h"

namespace hemiface {

// The displacement model's coefficients (per unit amount, in IOD or as fractions).
struct PhantomModel {
  // smile: the side's mouth corners (left 54 and inner 64; right 48 and 60) move `smile_out`
  // outward and `smile_up` up, a full smile pulled by zygomaticus major. The rest of that
  // side of the mouth and the cheek follow with fixed fractions (outward, up) of the corner's
  // movement, so the lips stay unfolded: upper lip next to the corner (53, 63 | 49, 61)
  // (0.5, 0.9), the next upper lip point (52 | 50) (0.2, 0.7), lower lip next to the corner
  // (55 | 59) (0.5, 0.5), the inner lower lip (65 | 67) (0.5, 0.9) so the inner lips lift
  // together, the next lower lip point (56 | 58) (0.3, 0.4), cheek jaw
  // points (12, 13 | 4, 3) (0.2, 0.3) and (0.15, 0.25).
  double smile_out = 0.16;
  double smile_up = 0.10;
  // brow: the side's five brow points (left 22-26, right 17-21) move up by `brow_up`.
  double brow_up = 0.08;
  // eye_close: upper lid points (left 43, 44; right 37, 38) move `eye_close` times the way to
  // the lower lid point below them (left 47, 46; right 41, 40).
  double eye_close = 0.9;
  // mouth_pull: each mouth point (48-67) on the side moves `mouth_pull_out` outward and
  // `mouth_pull_up` up times its distance from the mouth's midline over the corner's.
  double mouth_pull_out = 0.25;
  double mouth_pull_up = 0.05;

  nlohmann::json ToJson() const;
};

// Displacement of each of the 68 points from `neutral` (pan excluded) for an expression at
// the given amounts per side. Zero for neutral and pan.
// requires: neutral.rows() == 68, |p45 - p36| > 0.
Points PhantomDisplacement(const Points& neutral, PhantomExpression expression, double amount_left,
                           double amount_right, const PhantomModel& model = PhantomModel());

// The asymmetry a displacement injects, computed from the displacement alone (not with any
// hemiface measure, so validations are not circular): RMS over the scheme's mirror pairs
// (l, r), and midline points paired with themselves, of |d_l - Reflect(d_r)| / 2, divided by
// the IOD of `neutral` (scheme normalisation points). Reflect negates the component along the
// face's `across` axis ((x, y) -> (-x, y) for an upright face). Zero for any mirror-symmetric
// displacement. requires: displacement.rows() == neutral.rows() == scheme.num_points.
double InjectedAsymmetry(const LandmarkScheme& scheme, const Points& neutral, const Points& displacement);

// The mirror-symmetric shape nearest to `points`: each point averaged with its partner's
// mirror image, the mirror being the reflection that best maps the shape onto itself with
// partners swapped (reflect, then rigid Procrustes with det R = +1). Aligning the result's
// relabelled mirror image to it, as hemiface's Procrustes asymmetry does, leaves residuals
// of 0 up to rounding. Points without a partner are kept.
// requires: points.rows() == scheme.num_points.
Points SymmetrisedShape(const LandmarkScheme& scheme, const Points& points);

struct PhantomRendererOptions {
  // Warp the photo's face to its nearest mirror-symmetric shape (SymmetrisedShape) and use
  // that as the neutral face. A real face is not symmetric, and a measure of total asymmetry
  // is not additive in the injected part: on the Grace Hopper photo (asymmetry 0.024 of the
  // IOD) a left smile first cancels some of the face's own asymmetry. With a symmetric
  // neutral face the injected asymmetry is the whole asymmetry of every frame.
  bool symmetrise = true;
  PhantomModel model;
};

// Renders phantom frames from one photo and its landmarks: the neutral face plus 8 border
// points (image corners and edge midpoints) are triangulated once; each frame warps the
// photo so that its landmarks land on the frame's points (backward map, bilinear). Where
// nothing maps (after a pan) the frame is grey.
class PhantomRenderer {
 public:
  // Throws Error(kData) if `photo_landmarks` is not 68 finite points with |p45 - p36| >= 1 px.
  PhantomRenderer(cv::Mat image, Points photo_landmarks, const PhantomRendererOptions& options = PhantomRendererOptions());

  // The neutral face of the phantom: photo_landmarks, or their symmetrised shape.
  const Points& neutral() const { return neutral_; }
  const Points& photo_landmarks() const { return photo_landmarks_; }
  const PhantomRendererOptions& options() const { return options_; }
  const cv::Mat& image() const { return image_; }

  Points Displacement(const PhantomState& state) const;       // pan excluded
  Points Landmarks(const PhantomState& state) const;          // neutral + displacement + pan
  double InjectedAsymmetry(const PhantomState& state) const;  // of Displacement(state)

  // Throws Error(kData) naming the frame when the frame's points turn a triangle of the
  // warp over (amounts too large for this face: the warp would fold the image onto itself).
  void CheckUnfolded(const PhantomState& state) const;

  // The frame: same size and type as the photo. Throws as CheckUnfolded. Thread safe (const).
  cv::Mat Render(const PhantomState& state) const;

 private:
  cv::Mat image_;
  Points photo_landmarks_;
  PhantomRendererOptions options_;
  LandmarkScheme scheme_;  // iBUG 68: the pairs of InjectedAsymmetry
  Points neutral_;
  Points border_;  // 8 x 2
  std::vector<Triangle> triangles_;

  // The frame's landmarks and border points, where the triangles are drawn.
  Points Target(const PhantomState& state) const;
};

}  // namespace hemiface
