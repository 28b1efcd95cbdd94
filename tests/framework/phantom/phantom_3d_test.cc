// The 3-D phantom's renderer on the Grace Hopper photo: the fit to the photo, the symmetric
// face, turns, a one-sided smile, the jaw points on the rendered outline.

#include "framework/phantom/phantom_3d.h"

#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include "framework/phantom/phantom_2d.h"
#include "framework/util/errors.h"
#include "tests/support/test_support.h"

namespace hemiface {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Scene {
  cv::Mat photo = cv::imread(testing::GraceHopperPhoto(), cv::IMREAD_COLOR);
  Points landmarks = testing::RealFace68();
};

Eigen::VectorXd Weights(const std::string& name = "", double weight = 0) {
  const FaceMesh3d& mesh = BuiltinFaceMesh3d();
  Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh.expressions.size()));
  if (!name.empty()) w(mesh.ExpressionIndex(name)) = weight;
  return w;
}

// The nose tip's offset from the outer eye corners' midpoint along the eye line, over their distance.
double NoseOffset(const Points& p) {
  const Eigen::Vector2d eye = p.row(45).transpose() - p.row(36).transpose();
  return (p.row(30).transpose() - 0.5 * (p.row(45) + p.row(36)).transpose()).dot(eye) / eye.squaredNorm();
}

TEST_CASE("at the photo's own pose, without symmetrising, the phantom is the photo") {
  const Scene scene;
  REQUIRE_FALSE(scene.photo.empty());
  Phantom3dOptions options;
  options.symmetrise = false;
  const Phantom3dRenderer renderer(scene.photo, scene.landmarks, BuiltinFaceMesh3d(), BuiltinFaceModel3d(), options);
  const Phantom3dFrame frame = renderer.Render(renderer.photo_euler(), Weights());
  // The inner landmarks land where the photo has them; the jaw points on the outline, near.
  double inner = 0, jaw = 0;
  for (int i = 0; i < 68; ++i) {
    const double d = (frame.landmarks.row(i) - scene.landmarks.row(i)).norm();
    (i < 17 ? jaw : inner) = std::max(i < 17 ? jaw : inner, d);
  }
  // The face looks as in the photo (grey levels, where the face is rendered).
  cv::Mat difference;
  cv::absdiff(frame.image, scene.photo, difference);
  const double face_difference = cv::mean(difference, frame.face_mask)[0];
  MESSAGE("at the photo's pose: inner landmarks within " << inner << " px, jaw " << jaw << " px; face differs by "
                                                          << face_difference << " grey levels; " << renderer.Describe().dump());
  CHECK(inner < 0.5);
  CHECK(jaw < 8);
  CHECK(face_difference < 3);
  CHECK(cv::countNonZero(frame.face_mask) > 15000);
}

TEST_CASE("the symmetric face: no injected asymmetry, a symmetric frontal view, a one-sided smile on its side") {
  const Scene scene;
  const Phantom3dRenderer renderer(scene.photo, scene.landmarks, BuiltinFaceMesh3d(), BuiltinFaceModel3d());
  const Phantom3dFrame frontal = renderer.Render(Eigen::Vector3d::Zero(), Weights());
  CHECK(frontal.injected_asymmetry == 0);
  CHECK(frontal.image.size() == scene.photo.size());
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  // How far the frontal view is from its nearest mirror-symmetric shape (RMS over the IOD).
  const Points symmetric = SymmetrisedShape(scheme, frontal.landmarks);
  const double frontal_asymmetry = std::sqrt((frontal.landmarks - symmetric).rowwise().squaredNorm().mean()) /
                                   (frontal.landmarks.row(45) - frontal.landmarks.row(36)).norm();
  const Phantom3dFrame smile = renderer.Render(Eigen::Vector3d::Zero(), Weights("mouthSmile_L", 0.8));
  const Phantom3dFrame smile_right = renderer.Render(Eigen::Vector3d::Zero(), Weights("mouthSmile_R", 0.8));
  MESSAGE("frontal symmetric face: " << frontal_asymmetry << "; left smile at 0.8 injects " << smile.injected_asymmetry);
  CHECK(frontal_asymmetry < 0.005);
  CHECK(smile.injected_asymmetry > 0.01);
  CHECK(smile_right.injected_asymmetry == doctest::Approx(smile.injected_asymmetry).epsilon(0.01));
  // The subject's left mouth corner (54) rises, the right (48) stays.
  CHECK(smile.landmarks(54, 1) < frontal.landmarks(54, 1) - 2);
  CHECK(std::abs(smile.landmarks(48, 1) - frontal.landmarks(48, 1)) < 0.5);
}

TEST_CASE("turning: the nose leads, the pose is the one asked for, the jaw points lie on the rendered outline") {
  const Scene scene;
  const Phantom3dRenderer renderer(scene.photo, scene.landmarks, BuiltinFaceMesh3d(), BuiltinFaceModel3d());
  for (const double yaw : {-30.0, 30.0}) {
    CAPTURE(yaw);
    const Phantom3dFrame frame = renderer.Render(Eigen::Vector3d(0, yaw * kDeg, 0), Weights());
    CHECK(frame.euler.y() == doctest::Approx(yaw * kDeg));
    CHECK(frame.injected_asymmetry == 0);
    // Turning to the subject's own right (yaw > 0) takes the nose toward their right, the
    // image's left: the proxy is negative.
    CHECK((yaw > 0 ? -NoseOffset(frame.landmarks) : NoseOffset(frame.landmarks)) > 0.1);
    // Each jaw point but the chin: face 2 px inside it, no face 2 px outside it (across the
    // jaw line in the image).
    int on_outline = 0;
    for (int i = 0; i < 17; ++i) {
      if (i == 8) continue;
      const Eigen::Vector2d p = frame.landmarks.row(i).transpose();
      const Eigen::Vector2d tangent = (frame.landmarks.row(std::min(i + 1, 16)) - frame.landmarks.row(std::max(i - 1, 0))).transpose().normalized();
      Eigen::Vector2d out(tangent.y(), -tangent.x());
      const Eigen::Vector2d centre = frame.landmarks.middleRows(27, 9).colwise().mean().transpose();
      if (out.dot(p - centre) < 0) out = -out;
      auto face_at = [&](const Eigen::Vector2d& q) {
        return frame.face_mask.at<uchar>(static_cast<int>(std::lround(q.y())), static_cast<int>(std::lround(q.x()))) > 0;
      };
      on_outline += face_at(p - 2 * out) && !face_at(p + 2 * out);
    }
    CHECK(on_outline >= 15);
  }
}

TEST_CASE("landmarks that are not 68 finite points are refused") {
  const Scene scene;
  Points bad = scene.landmarks;
  bad(3, 0) = std::nan("");
  CHECK_THROWS_AS(Phantom3dRenderer(scene.photo, bad, BuiltinFaceMesh3d(), BuiltinFaceModel3d()), Error);
  CHECK_THROWS_AS(Phantom3dRenderer(scene.photo, scene.landmarks.topRows(60), BuiltinFaceMesh3d(), BuiltinFaceModel3d()), Error);
}

}  // namespace
}  // namespace hemiface
