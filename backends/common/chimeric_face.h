#pragma once
// Chimeric faces: one half of a face joined to its own mirror image about the face's midline
// (the left-left and right-right composites of facial-asymmetry research, Sackeim, Gur &
// Saucy 1978). A generic landmark model's shape prior pulls a one-sided expression toward
// symmetry; on a chimera the true shape is symmetric, so the prior agrees with the image, and
// each half's points can be read from the chimera that kept that half.

#include <opencv2/core.hpp>
#include <vector>

#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"

namespace hemiface {

// A line in the image: the points x with (x - point) . normal = 0. `normal` has unit length
// and points from the subject's right side to the subject's left.
struct FaceMidline {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();

  double SignedDistance(const Eigen::Vector2d& x) const { return (x - point).dot(normal); }
  Eigen::Vector2d Reflect(const Eigen::Vector2d& x) const { return x - 2 * SignedDistance(x) * normal; }
};

// The points the midline is fitted to: the scheme's "eyes" and "nose" regions when it has
// both (they move least with expressions), else all its points.
std::vector<int> MidlineFitPoints(const LandmarkScheme& scheme);

// The reflection line that maps the face's points onto their mirror partners best: it
// minimises, over the fit points, the sum over pairs (l, r) of |Reflect(p_l) - p_r|^2 and over
// midline points m of |Reflect(p_m) - p_m|^2 (closed form: the normal is the eigenvector of
// the smallest eigenvalue of 4 S_q - S_u, S_q the scatter of the pairs' midpoints and the
// midline points, S_u that of the pairs' vectors p_l - p_r; the line passes through their
// mean). Throws Error(kData) when the points are not the scheme's or give no pair to fit.
FaceMidline FitFaceMidline(const Points& landmarks, const LandmarkScheme& scheme);

// `image` with, inside `region` (clipped to the image), the half of the face on the subject's
// `side` (+1 left, -1 right; the side `midline.normal` points to is +1) kept and the other half
// replaced by the mirror image of the kept one (bilinear); outside `region` the image as it is.
// `out` is reused when it has the image's size and type; it must not be `image`.
void MakeChimera(const cv::Mat& image, const FaceMidline& midline, int side, const cv::Rect& region, cv::Mat* out);

// The face's points from its two chimeras' predictions: every point of the subject's left
// side (scheme pairs' `left`) from `kept_left`, of the right from `kept_right`, and midline
// (and unpaired) points from `face`, the prediction on the image itself (a chimera puts them
// on its midline, so it cannot see them move sideways). Throws Error(kData) when an argument
// is not the scheme's points.
Points CombineChimeras(const Points& face, const Points& kept_left, const Points& kept_right, const LandmarkScheme& scheme);

}  // namespace hemiface
