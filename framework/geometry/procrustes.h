#pragma once
// The one Procrustes implementation of hemiface, used by every measure and by model
// training: centring, scaling, weighted orthogonal Procrustes by SVD, distance.
//
// Comparing one half of a face with the other's mirror image must reflect explicitly and
// then allow only a proper rotation (det R = +1): an orthogonal Procrustes that may reflect
// can undo the mirroring and hide the asymmetry. allow_reflection therefore defaults to false.

#include <Eigen/Core>

#include "framework/geometry/landmarks.h"

namespace hemiface {

struct ProcrustesOptions {
  bool allow_scale = false;       // similarity (true) or rigid (false) alignment
  bool allow_reflection = false;  // if false, the rotation has det = +1
};

// Options for a similarity alignment (translation, scale, proper rotation).
inline ProcrustesOptions SimilarityOptions() {
  ProcrustesOptions o;
  o.allow_scale = true;
  return o;
}

// target ~= scale * rotation * source + translation, row by row.
struct ProcrustesResult {
  Eigen::Matrix2d rotation = Eigen::Matrix2d::Identity();
  double scale = 1.0;
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  Points aligned;                        // the source after the transform
  Eigen::VectorXd residuals;             // per-point distance |aligned_i - target_i|
  double weighted_sum_squares = 0.0;     // sum_i w_i |aligned_i - target_i|^2
  double rms = 0.0;                      // sqrt(weighted_sum_squares / sum_i w_i)
};

// Weighted centroid; weights may be empty (all 1). requires: weights sum > 0.
Eigen::Vector2d Centroid(const Points& points, const Eigen::VectorXd& weights = Eigen::VectorXd());

// Points minus their (weighted) centroid.
Points Centred(const Points& points, const Eigen::VectorXd& weights = Eigen::VectorXd());

// sqrt(sum_i w_i |p_i - centroid|^2 / sum_i w_i): the RMS distance from the centroid.
double RmsSize(const Points& points, const Eigen::VectorXd& weights = Eigen::VectorXd());

// Mirrors points about the vertical axis x = 0 (x -> -x). Labels are not changed.
Points ReflectX(const Points& points);

// Finds the transform minimising sum_i w_i |s R source_i + t - target_i|^2.
// requires: source.rows() == target.rows() >= 1, weights empty or of that size, >= 0, sum > 0.
// ensures: det(rotation) = +1 unless options.allow_reflection; scale = 1 unless allow_scale.
// Thread safe (pure function).
ProcrustesResult AlignProcrustes(const Points& source, const Points& target,
                                 const Eigen::VectorXd& weights = Eigen::VectorXd(),
                                 const ProcrustesOptions& options = ProcrustesOptions());

}  // namespace hemiface
