#include "framework/geometry/procrustes.h"

#include <doctest/doctest.h>

#include <Eigen/LU>

#include <cmath>

#include "tests/support/test_support.h"

using hemiface::AlignProcrustes;
using hemiface::Points;
using hemiface::ProcrustesOptions;

TEST_CASE("centroid, centring and RMS size") {
  Points p(4, 2);
  p << 0, 0, 2, 0, 2, 2, 0, 2;
  CHECK(hemiface::Centroid(p).isApprox(Eigen::Vector2d(1, 1)));
  CHECK(hemiface::Centred(p).colwise().sum().norm() < 1e-12);
  CHECK(hemiface::RmsSize(p) == doctest::Approx(std::sqrt(2.0)));
  Eigen::VectorXd w(4);
  w << 1, 0, 0, 0;
  CHECK(hemiface::Centroid(p, w).isApprox(Eigen::Vector2d(0, 0)));
}

TEST_CASE("recovers a rigid transform exactly") {
  const Points source = hemiface::testing::RealFace68();
  const Points target = hemiface::testing::SimilarityTransformed(source, 0.4, 1.0, 12.5, -7.0);
  const auto fit = AlignProcrustes(source, target);
  CHECK(fit.rms < 1e-9);
  CHECK(fit.rotation.determinant() == doctest::Approx(1.0));
  CHECK(std::atan2(fit.rotation(1, 0), fit.rotation(0, 0)) == doctest::Approx(0.4));
  CHECK(fit.scale == 1.0);
}

TEST_CASE("similarity alignment recovers the scale; rigid alignment does not") {
  const Points source = hemiface::testing::RealFace68();
  const Points target = hemiface::testing::SimilarityTransformed(source, -0.2, 1.7, 3, 4);
  ProcrustesOptions similarity;
  similarity.allow_scale = true;
  const auto fit = AlignProcrustes(source, target, Eigen::VectorXd(), similarity);
  CHECK(fit.scale == doctest::Approx(1.7));
  CHECK(fit.rms < 1e-9);
  CHECK(AlignProcrustes(source, target).rms > 1.0);
}

TEST_CASE("a proper rotation cannot undo a reflection; an orthogonal one can") {
  const Points source = hemiface::testing::RealFace68();
  const Points mirrored = hemiface::ReflectX(source);
  ProcrustesOptions may_reflect;
  may_reflect.allow_reflection = true;
  const auto reflecting = AlignProcrustes(source, mirrored, Eigen::VectorXd(), may_reflect);
  CHECK(reflecting.rms < 1e-9);
  CHECK(reflecting.rotation.determinant() == doctest::Approx(-1.0));
  const auto proper = AlignProcrustes(source, mirrored);
  CHECK(proper.rotation.determinant() == doctest::Approx(1.0));
  CHECK(proper.rms > 1.0);
}

TEST_CASE("weights: a zero-weight outlier does not disturb the fit") {
  const Points source = hemiface::testing::RealFace68();
  Points target = hemiface::testing::SimilarityTransformed(source, 0.1, 1.0, 5, 5);
  target(30, 0) += 50;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(68);
  w(30) = 0;
  const auto fit = AlignProcrustes(source, target, w);
  CHECK(fit.rms < 1e-9);
  CHECK(fit.residuals(30) == doctest::Approx(50.0));
}

TEST_CASE("hand-computed 2-point example") {
  // Source (0,0),(0,2); target (0,0),(0,1): centroids (0,1) and (0,0.5); both lie on the y
  // axis, so R = I, t = (0,-0.5); residuals 0.5 and 0.5, RMS 0.5.
  Points source(2, 2), target(2, 2);
  source << 0, 0, 0, 2;
  target << 0, 0, 0, 1;
  const auto fit = AlignProcrustes(source, target);
  CHECK(fit.rotation.isApprox(Eigen::Matrix2d::Identity()));
  CHECK(fit.translation.isApprox(Eigen::Vector2d(0, -0.5)));
  CHECK(fit.rms == doctest::Approx(0.5));
  CHECK(fit.weighted_sum_squares == doctest::Approx(0.5));
}
