#include "framework/geometry/procrustes.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cassert>
#include <cmath>

namespace hemiface {
namespace {

Eigen::VectorXd WeightsOrOnes(const Eigen::VectorXd& weights, Eigen::Index n) {
  if (weights.size() == 0) return Eigen::VectorXd::Ones(n);
  assert(weights.size() == n);
  return weights;
}

}  // namespace

Eigen::Vector2d Centroid(const Points& points, const Eigen::VectorXd& weights) {
  const Eigen::VectorXd w = WeightsOrOnes(weights, points.rows());
  assert(w.sum() > 0);
  return (points.transpose() * w) / w.sum();
}

Points Centred(const Points& points, const Eigen::VectorXd& weights) {
  const Eigen::Vector2d c = Centroid(points, weights);
  return points.rowwise() - c.transpose();
}

double RmsSize(const Points& points, const Eigen::VectorXd& weights) {
  const Eigen::VectorXd w = WeightsOrOnes(weights, points.rows());
  const Points centred = Centred(points, w);
  return std::sqrt((centred.rowwise().squaredNorm().array() * w.array()).sum() / w.sum());
}

Points ReflectX(const Points& points) {
  Points reflected = points;
  reflected.col(0) = -reflected.col(0);
  return reflected;
}

ProcrustesResult AlignProcrustes(const Points& source, const Points& target,
                                 const Eigen::VectorXd& weights, const ProcrustesOptions& options) {
  assert(source.rows() == target.rows() && source.rows() >= 1);
  const Eigen::VectorXd w = WeightsOrOnes(weights, source.rows());
  const Eigen::Vector2d source_centroid = Centroid(source, w);
  const Eigen::Vector2d target_centroid = Centroid(target, w);
  const Points x = source.rowwise() - source_centroid.transpose();
  const Points y = target.rowwise() - target_centroid.transpose();

  // Cross-covariance H = X^T W Y; with H = U S V^T the best rotation is R = V D U^T.
  const Eigen::Matrix2d h = x.transpose() * w.asDiagonal() * y;
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix2d d = Eigen::Matrix2d::Identity();
  if (!options.allow_reflection && (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(1, 1) = -1.0;

  ProcrustesResult result;
  result.rotation = svd.matrixV() * d * svd.matrixU().transpose();
  if (options.allow_scale) {
    const double source_ss = (x.rowwise().squaredNorm().array() * w.array()).sum();
    const double trace = (svd.singularValues().asDiagonal() * d).trace();
    result.scale = source_ss > 0 ? trace / source_ss : 1.0;
  }
  result.translation = target_centroid - result.scale * result.rotation * source_centroid;
  result.aligned = ((result.scale * source * result.rotation.transpose()).rowwise() +
                    result.translation.transpose());
  result.residuals = (result.aligned - target).rowwise().norm();
  result.weighted_sum_squares = (result.residuals.array().square() * w.array()).sum();
  result.rms = std::sqrt(result.weighted_sum_squares / w.sum());
  return result;
}

}  // namespace hemiface
