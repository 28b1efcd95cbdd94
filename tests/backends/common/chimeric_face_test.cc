// Chimeric faces: the midline fitted to a face, the chimera image about it, and the points
// combined from two chimeras.

#include "backends/common/chimeric_face.h"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>

#include "framework/util/errors.h"

namespace hemiface {
namespace {

// The scheme's symmetric reference face (midline x = 0), 100 px across, turned by `angle`
// (rad) and moved to (300, 200): its true midline passes through (300, 200) along the turned y
// axis.
Points TurnedReference(double angle) {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const Eigen::Matrix2d turn = Eigen::Rotation2Dd(angle).toRotationMatrix();
  Points p = (100 * scheme.reference_shape) * turn.transpose();
  p.rowwise() += Eigen::RowVector2d(300, 200);
  return p;
}

bool Identical(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF) == 0; }

}  // namespace

TEST_CASE("the midline of a symmetric face is its axis, whatever the turn, and the normal points to the subject's left") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  for (double angle : {0.0, 0.35, -1.2}) {
    CAPTURE(angle);
    const Points face = TurnedReference(angle);
    const FaceMidline midline = FitFaceMidline(face, scheme);
    const Eigen::Vector2d across = Eigen::Rotation2Dd(angle).toRotationMatrix() * Eigen::Vector2d::UnitX();
    // The subject's left eye's outer corner (45) lies on the side the normal points to.
    const double side = (face.row(45) - face.row(36)).dot(across.transpose()) > 0 ? 1 : -1;
    CHECK((midline.normal - side * across).norm() < 1e-9);
    CHECK(std::abs(midline.SignedDistance(Eigen::Vector2d(300, 200))) < 1e-9);
    CHECK(midline.SignedDistance(face.row(45).transpose()) > 0);
    // Every pair reflects onto its partner.
    for (const MirrorPair& pair : scheme.pairs)
      CHECK((midline.Reflect(face.row(pair.left).transpose()) - face.row(pair.right).transpose()).norm() < 1e-9);
  }
}

TEST_CASE("the midline is fitted to the eyes and nose: a one-sided smile does not move it, a shifted eye does") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const std::vector<int> fit = MidlineFitPoints(scheme);
  CHECK(fit.size() == 21);  // nose 27-35, eyes 36-47
  CHECK(fit.front() == 27);
  CHECK(fit.back() == 47);
  Points face = TurnedReference(0);
  const FaceMidline before = FitFaceMidline(face, scheme);
  face.row(54) += Eigen::RowVector2d(12, -8);  // the left mouth corner
  face.row(64) += Eigen::RowVector2d(10, -6);
  const FaceMidline smiling = FitFaceMidline(face, scheme);
  CHECK((smiling.point - before.point).norm() < 1e-12);
  CHECK((smiling.normal - before.normal).norm() < 1e-12);
  for (int i = 42; i <= 47; ++i) face.row(i) += Eigen::RowVector2d(6, 0);  // the whole left eye outward
  const FaceMidline shifted = FitFaceMidline(face, scheme);
  // Six of the fit's 21 points moved 6 px to the right: the line moves right, by less.
  CHECK(shifted.point.x() > before.point.x() + 0.5);
  CHECK(shifted.point.x() < before.point.x() + 6);
}

TEST_CASE("a midline needs the scheme's points and a mirror pair") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  CHECK_THROWS_AS(FitFaceMidline(Points::Zero(67, 2), scheme), Error);
  Points face = TurnedReference(0);
  face(30, 0) = std::nan("");
  CHECK_THROWS_AS(FitFaceMidline(face, scheme), Error);
  LandmarkScheme unpaired = scheme;
  unpaired.pairs.clear();
  try {
    FitFaceMidline(TurnedReference(0), unpaired);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kData);
    CHECK(std::string(e.what()).find("no mirror pair") != std::string::npos);
  }
}

TEST_CASE("a chimera keeps one half and mirrors it onto the other, only inside its region") {
  cv::Mat image(48, 64, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(256));
  FaceMidline vertical;  // x = 20, the subject's left at larger x
  vertical.point = Eigen::Vector2d(20, 0);
  vertical.normal = Eigen::Vector2d(1, 0);
  cv::Mat chimera;
  MakeChimera(image, vertical, +1, cv::Rect(0, 0, 64, 48), &chimera);
  CHECK(Identical(chimera.colRange(20, 64), image.colRange(20, 64)));
  for (int x = 0; x < 20; ++x) CHECK(Identical(chimera.col(x), image.col(40 - x)));
  MakeChimera(image, vertical, -1, cv::Rect(0, 0, 64, 48), &chimera);
  CHECK(Identical(chimera.colRange(0, 21), image.colRange(0, 21)));
  for (int x = 21; x <= 40; ++x) CHECK(Identical(chimera.col(x), image.col(40 - x)));
  // Beyond the reflection of the image's edge the edge column repeats.
  for (int x = 41; x < 64; ++x) CHECK(Identical(chimera.col(x), image.col(0)));
  // A region: outside it the image as it is; clipped to the image.
  MakeChimera(image, vertical, +1, cv::Rect(5, 10, 100, 20), &chimera);
  CHECK(Identical(chimera.rowRange(0, 10), image.rowRange(0, 10)));
  CHECK(Identical(chimera.rowRange(30, 48), image.rowRange(30, 48)));
  CHECK(Identical(chimera(cv::Rect(0, 10, 5, 20)), image(cv::Rect(0, 10, 5, 20))));
  CHECK(Identical(chimera(cv::Rect(10, 10, 1, 20)), image(cv::Rect(30, 10, 1, 20))));
}

TEST_CASE("a chimera about a slanted midline samples the mirror point (bilinear)") {
  // A linear ramp, which bilinear sampling reproduces exactly (up to the 8-bit rounding).
  cv::Mat image(80, 100, CV_8UC3);
  auto ramp = [](double x, double y) { return 20 + 1.5 * x + 0.8 * y; };
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) image.at<cv::Vec3b>(y, x) = cv::Vec3b::all(cv::saturate_cast<uchar>(ramp(x, y)));
  FaceMidline slanted;
  slanted.point = Eigen::Vector2d(50, 40);
  slanted.normal = Eigen::Vector2d(std::cos(0.3), std::sin(0.3));
  cv::Mat chimera;
  MakeChimera(image, slanted, -1, cv::Rect(20, 10, 60, 60), &chimera);
  int mirrored = 0;
  for (int y = 10; y < 70; ++y)
    for (int x = 20; x < 80; ++x) {
      const Eigen::Vector2d p(x, y);
      const int value = chimera.at<cv::Vec3b>(y, x)[0];
      if (slanted.SignedDistance(p) <= 0) {
        REQUIRE(value == image.at<cv::Vec3b>(y, x)[0]);
        continue;
      }
      const Eigen::Vector2d q = slanted.Reflect(p);
      if (q.x() < 0 || q.y() < 0 || q.x() > image.cols - 1 || q.y() > image.rows - 1) continue;
      ++mirrored;
      REQUIRE(std::abs(value - ramp(q.x(), q.y())) <= 1.0);
    }
  CHECK(mirrored > 1000);
}

TEST_CASE("points combined from two chimeras: each side from its own, the midline from the face") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const Points face = Points::Constant(68, 2, 1), left = Points::Constant(68, 2, 2), right = Points::Constant(68, 2, 3);
  const Points combined = CombineChimeras(face, left, right, scheme);
  CHECK(combined(45, 0) == 2);  // the subject's left eye's outer corner
  CHECK(combined(36, 0) == 3);  // the right's
  CHECK(combined(16, 1) == 2);
  CHECK(combined(0, 1) == 3);
  for (int m : scheme.midline) CHECK(combined(m, 0) == 1);
  CHECK_THROWS_AS(CombineChimeras(face, left, Points::Zero(5, 2), scheme), Error);
}

}  // namespace hemiface
