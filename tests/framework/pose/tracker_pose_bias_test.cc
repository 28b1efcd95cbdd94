// The tracker pose bias table: the shipped dlib table's form (mirror-consistent, for the
// pretrained model), the reader's errors, its removal from the frontal view, and the pose
// stage applying it.
#include "framework/pose/tracker_pose_bias.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "framework/geometry/landmark_scheme.h"
#include "framework/phantom/synthetic_face_3d.h"
#include "framework/pose/head_pose_stage.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"

namespace hemiface {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr const char* kPretrained = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

const char* const kSmallTable =
    "hemiface-tracker-bias 1\n"
    "# a comment\n"
    "name test\ntracker dlib\nmodel_sha256 abc\nscheme three\nnormalisation 0 2\nfaces 2\npoints 3\n"
    "0 0.1 0.2\n1 0 -0.5\n2 -0.1 0.2\n";

std::string ErrorOf(const std::string& text) {
  std::istringstream in(text);
  try {
    ReadTrackerPoseBias(in, "t.txt");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kModel);
    return e.what();
  }
  return "";
}

TEST_CASE("the shipped dlib table: 68 mirror-consistent points, for the pretrained model") {
  const TrackerPoseBias& bias = BuiltinDlib68PoseBias();
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  CHECK(bias.name == "dlib68");
  CHECK(bias.tracker == "dlib");
  CHECK(bias.scheme == scheme.name);
  CHECK(bias.normalisation_a == scheme.normalisation_a);
  CHECK(bias.normalisation_b == scheme.normalisation_b);
  CHECK(bias.faces >= 100);
  REQUIRE(bias.per_radian.rows() == 68);
  // scripts/derive_pose_bias.py pools each frame with its mirror image: a point's x slope is
  // its partner's, its y slope the partner's negative (0 on the midline).
  const std::vector<int> partner = scheme.MirrorPartners();
  for (int i = 0; i < 68; ++i) {
    CAPTURE(i);
    const int p = partner[static_cast<size_t>(i)];
    CHECK(bias.per_radian(i, 0) == bias.per_radian(p, 0));  // exact: the same decimals
    CHECK(bias.per_radian(i, 1) == -bias.per_radian(p, 1));
    CHECK(std::abs(bias.per_radian(i, 0)) < 0.5);  // a fraction of the IOD per radian
    CHECK(std::abs(bias.per_radian(i, 1)) < 0.5);
  }
  // Not a table of zeros: the jaw slides (docs/pose.md).
  CHECK(bias.per_radian.topRows(17).cwiseAbs().maxCoeff() > 0.05);
  if (std::filesystem::exists(kPretrained)) {
    CHECK(bias.model_sha256 == Sha256OfFile(kPretrained));
  } else {
    MESSAGE("SKIPPED the model hash check: " << kPretrained << " is absent");
  }
}

TEST_CASE("the built-in table goes with the pretrained dlib model only") {
  const TrackerPoseBias& dlib68 = BuiltinDlib68PoseBias();
  CHECK(BuiltinTrackerPoseBias("dlib", {{"model_sha256", dlib68.model_sha256}}) == &dlib68);
  CHECK(BuiltinTrackerPoseBias("dlib", {{"model_sha256", "0000"}}) == nullptr);  // a person-specific model
  CHECK(BuiltinTrackerPoseBias("dlib", nlohmann::json::object()) == nullptr);
  CHECK(BuiltinTrackerPoseBias("aam", {{"model_sha256", dlib68.model_sha256}}) == nullptr);
  CHECK(BuiltinTrackerPoseBias("dlib", nullptr) == nullptr);
}

TEST_CASE("reading a table, and its errors with the line") {
  std::istringstream in(kSmallTable);
  const TrackerPoseBias bias = ReadTrackerPoseBias(in, "t.txt");
  CHECK(bias.name == "test");
  CHECK(bias.faces == 2);
  CHECK(bias.normalisation_b == 2);
  CHECK(bias.per_radian(1, 1) == -0.5);
  CHECK(ErrorOf("hemiface-face3d 1\n").find("t.txt:1: not a hemiface tracker bias file") == 0);
  CHECK(ErrorOf("hemiface-tracker-bias 1\nname x\ncolour red\n").find("t.txt:3: unknown key 'colour'") == 0);
  CHECK(ErrorOf("hemiface-tracker-bias 1\nname x\npoints 3\n").find("must come before 'points'") != std::string::npos);
  std::string text = kSmallTable;
  CHECK(ErrorOf(text.replace(text.find("1 0 -0.5"), 8, "1 0 nan ")).find("t.txt:11: expected '1 AX AY'") == 0);
  text = kSmallTable;
  CHECK(ErrorOf(text.replace(text.find("1 0 -0.5"), 8, "5 0 -0.5")).find("t.txt:11:") == 0);
  CHECK(ErrorOf(std::string(kSmallTable) + "3 0 0\n").find("t.txt:13: unexpected line") == 0);
  CHECK(ErrorOf(std::string(kSmallTable).substr(0, std::string(kSmallTable).size() - 11)).find("expected 3 point lines") !=
        std::string::npos);
  text = kSmallTable;
  CHECK(ErrorOf(text.replace(text.find("normalisation 0 2"), 17, "normalisation 0 7")).find("among the 3 points") !=
        std::string::npos);
}

TEST_CASE("removal: each point moves by its slope times the yaw, in inter-ocular distances") {
  std::istringstream in(kSmallTable);
  const TrackerPoseBias bias = ReadTrackerPoseBias(in, "t.txt");
  Points frontal(3, 2);
  frontal << 0, 0, 5, 8, 40, 0;  // IOD (points 0 and 2) 40 px
  Points moved = frontal;
  bias.Remove(0.25, &moved);
  CHECK(moved(0, 0) == doctest::Approx(0 - 0.25 * 40 * 0.1));
  CHECK(moved(0, 1) == doctest::Approx(0 - 0.25 * 40 * 0.2));
  CHECK(moved(1, 1) == doctest::Approx(8 + 0.25 * 40 * 0.5));
  CHECK(moved(2, 0) == doctest::Approx(40 + 0.25 * 40 * 0.1));
  Points same = frontal;
  bias.Remove(0, &same);
  CHECK(same == frontal);
}

TEST_CASE("the pose stage removes the table from every fitted frame's frontal view, and says so") {
  const FaceModel3d& model = BuiltinFaceModel3d();
  const Camera camera = Camera::ForImage(640, 480);
  SyntheticFace3d face;
  face.euler = Eigen::Vector3d(0, 20 * kDeg, 0);
  const Landmarks landmarks = ProjectSyntheticFace3d(model, face, camera);
  HeadPoseStageOptions plain_options, biased_options;
  biased_options.tracker_bias = &BuiltinDlib68PoseBias();
  HeadPoseStage plain(model, plain_options, 640, 480), biased(model, biased_options, 640, 480);
  CHECK(plain.Describe()["tracker_bias"] == "none");
  CHECK(biased.Describe()["tracker_bias"]["name"] == "dlib68");
  const HeadPose a = plain.FitOne(landmarks), b = biased.FitOne(landmarks);
  REQUIRE(a.success);
  REQUIRE(b.success);
  CHECK(b.euler.y() == doctest::Approx(a.euler.y()));
  Points expected = a.frontal;
  BuiltinDlib68PoseBias().Remove(a.euler.y(), &expected);
  CHECK((b.frontal - expected).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((b.frontal - a.frontal).cwiseAbs().maxCoeff() > 1.0);  // pixels: the table matters at 20 deg

  Frame frame;
  TrackResult track;
  track.success = true;
  track.landmarks = landmarks;
  biased.Process(frame, &track);
  REQUIRE(track.pose);
  CHECK((track.pose->frontal - expected).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((biased.FitAsInSequence({&landmarks}).frontal - expected).cwiseAbs().maxCoeff() < 1e-9);

  HeadPoseStageOptions wrong;
  std::istringstream in(kSmallTable);
  const TrackerPoseBias three = ReadTrackerPoseBias(in, "t.txt");
  wrong.tracker_bias = &three;
  std::string error;
  CHECK_FALSE(wrong.Check(model, &error));
  CHECK(error == "pose: the tracker bias 'test' has 3 points, the 3-D model 68");
}

}  // namespace
}  // namespace hemiface
