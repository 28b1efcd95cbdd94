#include "measures/movement.h"

#include <doctest/doctest.h>

#include <random>

#include "framework/phantom/synthetic_face_3d.h"
#include "framework/pose/head_pose_fitter.h"
#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

std::vector<double> Move(const Points& neutral, const Points& current, bool allow_scale = false) {
  MovementOptions options;
  options.neutral = neutral;
  options.allow_scale = allow_scale;
  auto measure = CreateMovement(options, LandmarkScheme::IBug68());
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(current);
  const MeasureResult r = measure->Compute(Frame(), track);
  REQUIRE(r.valid);
  return r.values;
}

}  // namespace

TEST_CASE("no movement for the neutral face itself or a rigid motion of it") {
  const Points neutral = testing::RealFace68();
  for (double v : {Move(neutral, neutral)[0], Move(neutral, testing::SimilarityTransformed(neutral, 0.3, 1.0, 20, -5))[2]}) CHECK(std::abs(v) < 1e-9);
  CHECK(Move(neutral, testing::SimilarityTransformed(neutral, 0.0, 1.2, 0, 0))[2] > 1.0);                 // rigid: a zoom counts as movement
  CHECK(std::abs(Move(neutral, testing::SimilarityTransformed(neutral, 0.2, 1.2, 3, 3), true)[2]) < 1e-9);  // unless scale is allowed
}

TEST_CASE("a left-only mouth pull moves the left half only: laterality +1") {
  const Points neutral = testing::RealFace68();
  Points smile = neutral;
  smile(54, 0) += 6;  // subject's left mouth corner (image right) out and up
  smile(54, 1) -= 4;
  smile(64, 0) += 4;
  const std::vector<double> v = Move(neutral, smile);
  CHECK(v[0] > 0.5);
  CHECK(v[1] < 1e-9);
  CHECK(v[2] == doctest::Approx(0.5 * v[0]));
  const double iod = (neutral.row(36) - neutral.row(45)).norm();
  CHECK(v[3] == doctest::Approx(v[0] / iod));
  CHECK(v[6] == doctest::Approx(1.0));
  Points right_smile = neutral;
  right_smile(48, 0) -= 6;
  CHECK(Move(neutral, right_smile)[6] == doctest::Approx(-1.0));
  const std::vector<double> both = Move(neutral, testing::SimilarityTransformed(neutral, 0, 1, 0, 0));
  CHECK(std::isnan(both[6]));  // no movement at all: laterality undefined, not 0
}

TEST_CASE("the automatic neutral is a still, typical frame") {
  const Points face = testing::RealFace68();
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<NeutralCandidate> candidates;
  for (int i = 0; i < 40; ++i) {
    Points p = testing::SimilarityTransformed(face, 0.01 * i, 1.0 + 0.002 * i, 2.0 * i, 0);  // the head drifts: not movement
    if (i >= 30) {  // the last quarter: a growing, changing expression (the mouth opens)
      for (int m = 55; m <= 59; ++m) p(m, 1) += 2.5 * (i - 29);
      p(54, 1) -= 1.5 * (i - 29);
    }
    for (Eigen::Index r = 0; r < p.rows(); ++r) p(r, 1) += noise(random);
    candidates.push_back({i, i != 3, p});  // frame 3 lost
  }
  const int chosen = ChooseNeutralFrame(candidates);
  CAPTURE(chosen);
  CHECK(chosen >= 0);
  CHECK(chosen < 30);
  CHECK(chosen != 3);
  std::vector<NeutralCandidate> none = {{0, false, Points()}};
  CHECK(ChooseNeutralFrame(none) == -1);
}

TEST_CASE("bad neutral faces are usage errors") {
  MovementOptions options;
  CHECK_THROWS_AS(CreateMovement(options, LandmarkScheme::IBug68()), Error);
  options.neutral = Points::Zero(68, 2);
  std::string error;
  CHECK_FALSE(options.Check(LandmarkScheme::IBug68(), &error));
  CHECK(error.find("normalisation points coincide") != std::string::npos);
}

// Movement in the head's frame: a synthetic face of the 3-D model, fitted by the pose step.
TEST_CASE("with the pose step, turning the head is not movement; a one-sided smile at 20 deg of yaw is") {
  const FaceModel3d& model = BuiltinFaceModel3d();
  const Camera camera = Camera::ForImage(640, 480);
  HeadPoseFitter fitter(model, HeadPoseFitOptions());
  SyntheticFace3d face;
  face.position_mm = Eigen::Vector3d(20, -10, 600);
  auto fit = [&](const SyntheticFace3d& f) {
    PoseFitState state;
    TrackResult track;
    track.success = true;
    track.landmarks = ProjectSyntheticFace3d(model, f, camera);
    track.pose = fitter.Fit(track.landmarks, camera, &state);
    REQUIRE(track.pose->success);
    return track;
  };
  const TrackResult neutral = fit(face);
  MovementOptions options;
  options.neutral = neutral.pose->frontal;
  options.neutral_px_per_mm = neutral.pose->px_per_mm;
  options.pose_corrected = true;
  auto head_frame = CreateMovement(options, LandmarkScheme::IBug68());
  MovementOptions image_options;
  image_options.neutral = neutral.landmarks.points;
  auto image_plane = CreateMovement(image_options, LandmarkScheme::IBug68());

  SyntheticFace3d turned = face;
  turned.euler = Eigen::Vector3d(0.1, 20 * 3.14159265358979 / 180, -0.05);
  turned.position_mm.z() = 800;  // and further away
  const TrackResult t = fit(turned);
  const double image_movement = image_plane->Compute(Frame(), t).values[5];
  const double head_movement = head_frame->Compute(Frame(), t).values[5];
  MESSAGE("turned 20 deg, no expression: movement " << head_movement << " in the head frame, " << image_movement << " in the image");
  CHECK(image_movement > 0.05);
  CHECK(head_movement < 0.1 * image_movement);

  turned.expression = Eigen::VectorXd::Zero(model.expression.cols());
  turned.expression(model.ExpressionIndex("mouthSmile_L")) = 0.8;
  const MeasureResult smile = head_frame->Compute(Frame(), fit(turned));
  MESSAGE("left smile at 20 deg: movement left " << smile.values[3] << ", right " << smile.values[4] << ", laterality "
                                                << smile.values[6]);
  CHECK(smile.values[6] > 0.5);
  // A frame without a pose has no value in the head frame.
  TrackResult no_pose = t;
  no_pose.pose.reset();
  CHECK_FALSE(head_frame->Compute(Frame(), no_pose).valid);
}
