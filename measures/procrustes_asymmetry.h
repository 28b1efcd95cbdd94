#pragma once
// Procrustes shape asymmetry (the MSc report's "Measure One", done right).
//
// Per frame: take the subject's left-side points and, by the scheme's mirror pairs, their
// partners on the right side; reflect the right-side points explicitly (x -> -x); find the
// translation and PROPER rotation (det = +1, no scale) that best aligns the reflected right
// side to the left side (weighted least squares); the RMS residual is the asymmetry.
// Midline points (optional, on by default) are paired with themselves: a chin or mouth
// midline pulled to one side counts as asymmetry.
//
// Columns:
//   procrustes_asym_px     RMS residual in pixels (as the report measured it)
//   procrustes_asym        the same divided by the inter-ocular distance (scheme's
//                          normalisation points; iBUG 68: outer eye corners 36-45)
//   procrustes_asym_<r>    per region r: RMS residual of the rows of region r under the
//                          whole-face alignment, normalised. Regions decompose the total;
//                          they are not aligned separately.
//   procrustes_asym_image  with pose_corrected: procrustes_asym of the image's landmarks.
// With pose_corrected every other column is of the face seen from the front (pixels at the
// face's distance for procrustes_asym_px).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "framework/core/measure.h"
#include "framework/geometry/landmark_scheme.h"

namespace hemiface {

struct ProcrustesAsymmetryOptions {
  // Regions whose points take part; empty = all points of the scheme.
  std::vector<std::string> regions;
  // Explicit point indices to take part, instead of regions; empty = use `regions`.
  std::vector<int> points;
  // Weight per region (default 1); a pair's weight is the mean of its two points' weights.
  std::map<std::string, double> region_weights;
  // Pair midline points with themselves.
  bool include_midline = true;
  // Measure the face as seen from the front (HeadPose::frontal, from the pipeline's pose
  // step) instead of the image; the image-plane procrustes_asym is kept as the extra column
  // procrustes_asym_image. A frame without a pose, or one the pose stage excluded (turned
  // beyond the yaw limit), gets no values, with the pose's reason.
  bool pose_corrected = false;

  // Checks bounds and names against the scheme.
  bool Check(const LandmarkScheme& scheme, std::string* error) const;
};

// Throws Error(kUsage) when options.Check fails.
std::unique_ptr<Measure> CreateProcrustesAsymmetry(const ProcrustesAsymmetryOptions& options,
                                                   const LandmarkScheme& scheme);

}  // namespace hemiface
