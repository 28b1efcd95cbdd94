#include "measures/texture_reflection.h"

#include <doctest/doctest.h>

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/phantom/synthetic_face_3d.h"
#include "framework/pose/head_pose_fitter.h"
#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

// A mirror-symmetric picture (the photo's left half reflected onto its right) with the
// symmetric face's landmarks centred on its axis.
struct SymmetricScene {
  cv::Mat image;
  Points landmarks;
};

SymmetricScene MakeSymmetricScene() {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  REQUIRE_FALSE(photo.empty());
  SymmetricScene scene;
  scene.image = photo.clone();
  const int w = scene.image.cols;
  for (int y = 0; y < scene.image.rows; ++y)
    for (int x = w / 2; x < w; ++x) scene.image.at<cv::Vec3b>(y, x) = scene.image.at<cv::Vec3b>(y, w - 1 - x);
  scene.landmarks = testing::SymmetricFace68();
  scene.landmarks.col(0).array() += 0.5 * (w - 1);
  return scene;
}

MeasureResult MeasureTexture(const TextureReflectionOptions& options, const cv::Mat& image, const Points& landmarks) {
  auto measure = CreateTextureReflection(options, LandmarkScheme::IBug68());
  Frame frame;
  frame.image = image;
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(landmarks);
  return measure->Compute(frame, track);
}

}  // namespace

TEST_CASE("columns: mean, median, one per region") {
  auto measure = CreateTextureReflection({}, LandmarkScheme::IBug68());
  CHECK(measure->ColumnNames() == std::vector<std::string>{"texture_asym_mean", "texture_asym_median", "texture_asym_brows",
                                                           "texture_asym_eyes", "texture_asym_jaw", "texture_asym_mouth",
                                                           "texture_asym_nose"});
  CHECK(measure->Describe()["mirror_pixel_pairs"].get<int>() > 4000);
}

TEST_CASE("a mirror-symmetric face scores near zero; painting one cheek raises it") {
  const SymmetricScene scene = MakeSymmetricScene();
  const MeasureResult symmetric = MeasureTexture({}, scene.image, scene.landmarks);
  REQUIRE(symmetric.valid);
  MESSAGE("symmetric scene: mean " << symmetric.values[0] << " grey levels");
  CHECK(symmetric.values[0] < 1.0);  // interpolation only
  cv::Mat marked = scene.image.clone();
  // A dark patch on the subject's left cheek (image right of the axis, below the eye).
  const cv::Point cheek(static_cast<int>(scene.landmarks(13, 0) - 25), static_cast<int>(scene.landmarks(13, 1) - 10));
  cv::circle(marked, cheek, 14, cv::Scalar(20, 20, 20), cv::FILLED);
  const MeasureResult asymmetric = MeasureTexture({}, marked, scene.landmarks);
  REQUIRE(asymmetric.valid);
  CHECK(asymmetric.values[0] > symmetric.values[0] + 2.0);
  CHECK(asymmetric.values[4] > asymmetric.values[2]);  // jaw region (the cheek) more than brows
}

TEST_CASE("equalising the halves removes light from one side") {
  const SymmetricScene scene = MakeSymmetricScene();
  cv::Mat lit = scene.image.clone();
  const int w = lit.cols;
  lit(cv::Rect(w / 2, 0, w - w / 2, lit.rows)) += cv::Scalar(40, 40, 40);  // the subject's left half brighter
  const MeasureResult equalised = MeasureTexture({}, lit, scene.landmarks);
  TextureReflectionOptions raw;
  raw.equalise_halves = false;
  const MeasureResult not_equalised = MeasureTexture(raw, lit, scene.landmarks);
  REQUIRE(equalised.valid);
  REQUIRE(not_equalised.valid);
  CHECK(equalised.values[0] < 3.0);
  CHECK(not_equalised.values[0] > 25.0);
}

TEST_CASE("frames without a face or an image give no value; bad options are usage errors") {
  auto measure = CreateTextureReflection({}, LandmarkScheme::IBug68());
  CHECK_FALSE(measure->Compute(Frame(), TrackResult()).valid);
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(testing::RealFace68());
  const MeasureResult no_image = measure->Compute(Frame(), track);
  CHECK_FALSE(no_image.valid);
  CHECK(no_image.message == "no image");
  TextureReflectionOptions bad;
  bad.pixels_per_iod = 2;
  CHECK_THROWS_AS(CreateTextureReflection(bad, LandmarkScheme::IBug68()), Error);
  LandmarkScheme no_reference = LandmarkScheme::IBug68();
  no_reference.reference_shape.resize(0, 2);
  CHECK_THROWS_AS(CreateTextureReflection({}, no_reference), Error);
  LandmarkScheme lopsided = LandmarkScheme::IBug68();
  lopsided.reference_shape(54, 0) += 0.1;
  CHECK_THROWS_AS(CreateTextureReflection({}, lopsided), Error);
}

// The pose mask: triangles of a synthetic face of the 3-D model, fitted by the pose step.
TEST_CASE("with the pose step, the parts that turn away are left out, on either side alike") {
  const FaceModel3d& model = BuiltinFaceModel3d();
  const Camera camera = Camera::ForImage(640, 480);
  HeadPoseFitter fitter(model, HeadPoseFitOptions());
  const SymmetricScene scene = MakeSymmetricScene();
  TextureReflectionOptions options;
  options.pose_masked = true;
  auto measure = CreateTextureReflection(options, LandmarkScheme::IBug68());
  REQUIRE(measure->ColumnNames().back() == "texture_pairs_used");
  Frame frame;
  frame.image = scene.image;
  // The scene's image and landmarks, with the pose of a synthetic face turned `yaw_deg`.
  auto at_yaw = [&](double yaw_deg) {
    SyntheticFace3d face;
    face.position_mm = Eigen::Vector3d(0, 0, 600);
    face.euler = Eigen::Vector3d(0, yaw_deg * 3.14159265358979 / 180, 0);
    PoseFitState state;
    TrackResult track;
    track.success = true;
    track.landmarks = Landmarks::AllVisible(scene.landmarks);
    track.pose = fitter.Fit(ProjectSyntheticFace3d(model, face, camera), camera, &state);
    REQUIRE(track.pose->success);
    const MeasureResult result = measure->Compute(frame, track);
    REQUIRE(result.valid);
    return result;
  };
  const double frontal = at_yaw(0).values.back(), right = at_yaw(30).values.back(), left = at_yaw(-30).values.back();
  MESSAGE("mirror pairs compared: " << frontal << " frontal, " << right << " at 30 deg, " << left << " at -30 deg");
  CHECK(frontal > 0.7);
  CHECK(right < frontal - 0.1);
  CHECK(right == doctest::Approx(left).epsilon(0.1));
  CHECK(std::isfinite(at_yaw(30).values[6]));  // the nose is still compared
  CHECK(at_yaw(0).values[0] < 1.0);            // the symmetric scene stays symmetric
  // No pose, or a frame the pose stage excluded: no value, with the pose's reason.
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(scene.landmarks);
  CHECK(measure->Compute(frame, track).message == "no head pose");
  track.pose = HeadPose();
  track.pose->success = true;
  track.pose->excluded = true;
  track.pose->message = "head turned 38 deg, limit 35 deg";
  CHECK(measure->Compute(frame, track).message == "head turned 38 deg, limit 35 deg");
  options.max_surface_angle_deg = 95;
  CHECK_THROWS_AS(CreateTextureReflection(options, LandmarkScheme::IBug68()), Error);
}
