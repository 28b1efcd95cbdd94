// The pose stage's turn calibration (HeadPoseStageOptions::turn_calibration): a jaw outline
// placed with a face-specific displacement in proportion to the yaw, as trackers place it,
// is removed from the frontal view once the video has turned; so is the inner points' turn
// from an identity fitted near the mean face; an expression held at turns to both sides
// keeps its shape; the slope is causal, frames beyond the yaw limit do not enter it, a
// resumed run's replayed frames rebuild it exactly, and independent photos get none.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "framework/phantom/synthetic_face_3d.h"
#include "framework/pose/head_pose_stage.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kWidth = 640, kHeight = 480;

// A per-point slope (image pixels per radian of yaw, over the frontal inter-ocular distance)
// that differs between the sides, as no single table for all faces can follow.
Eigen::Vector2d JawSlope(int i) { return Eigen::Vector2d(0.08 + 0.01 * (i % 5), i < 8 ? -0.06 : 0.10); }

struct Sequence {
  std::vector<double> yaw_deg;
  std::vector<bool> smile;
};

// Turns 0 -> +30 -> -30 -> 0 (deg) over `frames` frames.
void AddSweep(Sequence* s, int frames) {
  for (int f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / frames;
    s->yaw_deg.push_back(30 * std::sin(2 * 3.14159265358979323846 * t));
    s->smile.push_back(false);
  }
}

void AddHeld(Sequence* s, double yaw_deg, bool smile, int frames) {
  for (int f = 0; f < frames; ++f) {
    s->yaw_deg.push_back(yaw_deg);
    s->smile.push_back(smile);
  }
}

// The landmarks of frame f, the jaw displaced by JawSlope (when `biased`).
Landmarks FrameLandmarks(const FaceModel3d& model, const Sequence& s, size_t f, bool biased) {
  const Camera camera = Camera::ForImage(kWidth, kHeight);
  SyntheticFace3d face;
  face.identity = Eigen::VectorXd::Zero(10);
  face.identity(0) = 0.8;
  face.identity(3) = -0.6;
  face.expression = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.expression_names.size()));
  if (s.smile[f]) face.expression(model.ExpressionIndex("mouthSmile_L")) = 0.8;
  face.euler = Eigen::Vector3d(0, s.yaw_deg[f] * kDeg, 0);
  Landmarks lm = ProjectSyntheticFace3d(model, face, camera);
  if (biased) {
    SyntheticFace3d frontal = face;
    frontal.euler.setZero();
    const Landmarks front = ProjectSyntheticFace3d(model, frontal, camera);
    const double iod = (front.points.row(36) - front.points.row(45)).norm();
    for (int i = 0; i <= 16; ++i) lm.points.row(i) += (s.yaw_deg[f] * kDeg * iod) * JawSlope(i).transpose();
  }
  return lm;
}

// The frontal points over the inter-ocular distance, centred on the eye corners' midpoint.
Points Normalised(const Points& frontal) {
  const Eigen::RowVector2d centre = 0.5 * (frontal.row(36) + frontal.row(45));
  const double iod = (frontal.row(36) - frontal.row(45)).norm();
  Points p = frontal;
  for (Eigen::Index i = 0; i < p.rows(); ++i) p.row(i) = (p.row(i) - centre) / iod;
  return p;
}

// Frame f of a video (the first starts the sequence), without an image.
Frame FrameOf(size_t f) {
  Frame frame;
  frame.index = static_cast<int64_t>(f);
  frame.starts_sequence = f == 0;
  return frame;
}

// Runs `s` through a stage; returns every frame's normalised frontal points (empty when excluded).
std::vector<Points> Run(HeadPoseStage* stage, const Sequence& s, bool biased) {
  const FaceModel3d& model = BuiltinFaceModel3d();
  std::vector<Points> jaws;
  for (size_t f = 0; f < s.yaw_deg.size(); ++f) {
    TrackResult track;
    track.success = true;
    track.landmarks = FrameLandmarks(model, s, f, biased);
    stage->Process(FrameOf(f), &track);
    REQUIRE(track.pose);
    REQUIRE(track.pose->success);
    jaws.push_back(track.pose->excluded ? Points() : Normalised(track.pose->frontal));
  }
  return jaws;
}

// The largest distance between corresponding jaw points (0-16), or inner points (17-67).
double Deviation(const Points& a, const Points& b) { return (a - b).topRows(17).rowwise().norm().maxCoeff(); }
double InnerDeviation(const Points& a, const Points& b) { return (a - b).bottomRows(51).rowwise().norm().maxCoeff(); }

TEST_CASE("a jaw displaced in proportion to the yaw is removed once the video has turned") {
  const FaceModel3d& model = BuiltinFaceModel3d();
  Sequence s;
  AddHeld(&s, 0, false, 10);
  AddSweep(&s, 120);  // the calibration learns here
  AddSweep(&s, 120);  // and is judged here
  HeadPoseStageOptions on, off;
  off.turn_calibration = "none";
  HeadPoseStage calibrated(model, on, kWidth, kHeight), plain(model, off, kWidth, kHeight);
  const std::vector<Points> with = Run(&calibrated, s, true), without = Run(&plain, s, true);
  // The frontal jaw of frame 0 (yaw 0) is the reference: a turn should not move it.
  double worst_with = 0, worst_without = 0;
  for (size_t f = 130; f < s.yaw_deg.size(); ++f) {
    worst_with = std::max(worst_with, Deviation(with[f], with[0]));
    worst_without = std::max(worst_without, Deviation(without[f], without[0]));
  }
  MESSAGE("second sweep, frontal jaw's largest move over the IOD: calibrated " << worst_with << ", not " << worst_without);
  CHECK(worst_without > 0.05);  // 0.1-0.14 of the IOD per radian at 30 deg
  CHECK(worst_with < 0.2 * worst_without);
  CHECK(worst_with < 0.015);
  // The inner points: the identity is not fitted (the mean face for one that is not), so their
  // depth is off and the frontal view follows the turn a little; "all" removes that too, "jaw"
  // does not touch them.
  HeadPoseStageOptions jaw_only;
  jaw_only.turn_calibration = "jaw";
  HeadPoseStage jaw_stage(model, jaw_only, kWidth, kHeight);
  const std::vector<Points> jaw = Run(&jaw_stage, s, true);
  double inner_with = 0, inner_without = 0, inner_jaw = 0, jaw_jaw = 0;
  for (size_t f = 130; f < s.yaw_deg.size(); ++f) {
    inner_with = std::max(inner_with, InnerDeviation(with[f], with[0]));
    inner_without = std::max(inner_without, InnerDeviation(without[f], without[0]));
    inner_jaw = std::max(inner_jaw, InnerDeviation(jaw[f], jaw[0]));
    jaw_jaw = std::max(jaw_jaw, Deviation(jaw[f], jaw[0]));
  }
  MESSAGE("inner points' largest move: calibrated " << inner_with << ", not " << inner_without << ", jaw only " << inner_jaw
                                                    << " (its jaw " << jaw_jaw << ")");
  // (A slope removes what is linear in the yaw, not the rest.)
  CHECK(inner_with < 0.75 * inner_without);
  CHECK(inner_jaw == doctest::Approx(inner_without).epsilon(1e-9));
  CHECK(jaw_jaw < 0.2 * worst_without);

  const nlohmann::json counts = calibrated.RunCounts()["turn_calibration"];
  CHECK(counts["frames"] == static_cast<int64_t>(s.yaw_deg.size()));
  CHECK(counts["yaw_sd_deg"].get<double>() == doctest::Approx(30 / std::sqrt(2.0)).epsilon(0.1));
  REQUIRE(counts["slopes_per_radian"].size() == 68);
  CHECK_FALSE(plain.RunCounts().contains("turn_calibration"));
  CHECK(plain.Describe()["turn_calibration"] == "none");
  CHECK(calibrated.Describe()["turn_calibration"]["prior_rad2"] == 0.01);
}

TEST_CASE("a one-sided smile held at turns to both sides keeps its jaw") {
  const FaceModel3d& model = BuiltinFaceModel3d();
  Sequence s;
  AddSweep(&s, 120);
  AddHeld(&s, 0, true, 30);
  AddHeld(&s, 20, true, 30);
  AddHeld(&s, -20, true, 30);
  AddHeld(&s, 0, true, 30);
  HeadPoseStageOptions on, off;
  off.turn_calibration = "none";
  HeadPoseStage calibrated(model, on, kWidth, kHeight), plain(model, off, kWidth, kHeight);
  // Unbiased landmarks; the identity is not fitted (the mean face), so the frontal jaw does
  // follow the turn a little, and the sweep teaches the calibration that. The smile, held at
  // 0, +20 and -20 deg, should read the same at each yaw, and the slope should not change
  // while it is held.
  const std::vector<Points> with = Run(&calibrated, s, false), without = Run(&plain, s, false);
  double turned_with = 0, turned_without = 0;
  for (size_t f = 150; f < 240; ++f) {
    turned_with = std::max(turned_with, Deviation(with[f], with[135]));
    turned_without = std::max(turned_without, Deviation(without[f], without[135]));
  }
  const double smile_moves = Deviation(without[135], without[0]);
  MESSAGE("smile held at +-20 deg against 0: the frontal jaw differs by " << turned_with << " of the IOD calibrated, "
                                                                           << turned_without << " not (the smile moves it by "
                                                                           << smile_moves << ")");
  CHECK(smile_moves > 0.02);
  CHECK(turned_with < turned_without);
  CHECK(turned_with < 0.25 * smile_moves);
}

TEST_CASE("the slope is causal, frames beyond the yaw limit stay out, replayed frames rebuild it, stills have none") {
  const FaceModel3d& model = BuiltinFaceModel3d();
  Sequence s;
  AddSweep(&s, 60);
  AddHeld(&s, 40, false, 10);  // beyond the 35 deg limit
  AddSweep(&s, 60);
  HeadPoseStageOptions options;
  HeadPoseStage whole(model, options, kWidth, kHeight);
  const std::vector<Points> reference = Run(&whole, s, true);
  CHECK(whole.RunCounts()["turn_calibration"]["frames"] == static_cast<int64_t>(s.yaw_deg.size() - 10));
  CHECK(whole.RunCounts()["excluded"] == 10);

  // Causal: a video cut after frame 80 gives its frames the same values.
  Sequence first = s;
  first.yaw_deg.resize(80);
  first.smile.resize(80);
  HeadPoseStage cut(model, options, kWidth, kHeight);
  const std::vector<Points> partial = Run(&cut, first, true);
  for (size_t f = 0; f < 80; ++f)
    if (reference[f].size()) CHECK((partial[f] - reference[f]).cwiseAbs().maxCoeff() < 1e-12);

  // A resumed run: frames 0-89 replayed (from frames.csv), 85-89 again as the tracker's
  // warm-up, then the rest processed: the same values as the uninterrupted run.
  HeadPoseStage resumed(model, options, kWidth, kHeight);
  for (size_t f = 0; f < 90; ++f) {
    TrackResult track;
    track.success = true;
    track.landmarks = FrameLandmarks(model, s, f, true);
    resumed.Replay(FrameOf(f), &track);
  }
  CHECK(resumed.RunCounts()["fitted"] == 0);
  for (size_t f = 85; f < s.yaw_deg.size(); ++f) {
    TrackResult track;
    track.success = true;
    track.landmarks = FrameLandmarks(model, s, f, true);
    resumed.Process(FrameOf(f), &track);
    REQUIRE(track.pose);
    if (f >= 90 && reference[f].size()) CHECK((Normalised(track.pose->frontal) - reference[f]).cwiseAbs().maxCoeff() < 1e-9);
  }
  CHECK(resumed.RunCounts()["turn_calibration"]["frames"] == whole.RunCounts()["turn_calibration"]["frames"]);

  // Independent photos (--stills: every frame starts a sequence): nothing is calibrated.
  HeadPoseStageOptions off;
  off.turn_calibration = "none";
  HeadPoseStage stills(model, options, kWidth, kHeight), plain(model, off, kWidth, kHeight);
  for (size_t f = 0; f < 60; ++f) {
    Frame frame = FrameOf(f);
    frame.starts_sequence = true;
    TrackResult a, b;
    a.success = b.success = true;
    a.landmarks = b.landmarks = FrameLandmarks(model, s, f, true);
    stills.Process(frame, &a);
    plain.Process(frame, &b);
    REQUIRE(a.pose);
    REQUIRE(b.pose);
    CHECK((a.pose->frontal - b.pose->frontal).cwiseAbs().maxCoeff() < 1e-12);
  }
  CHECK(stills.RunCounts()["turn_calibration"]["frames"] == 1);

  HeadPoseStageOptions bad;
  bad.turn_calibration_prior_rad2 = 0;
  std::string error;
  CHECK_FALSE(bad.Check(model, &error));
  CHECK(error == "pose: the turn calibration's prior must be > 0 rad^2");
  bad = HeadPoseStageOptions();
  bad.turn_calibration = "inner";
  CHECK_FALSE(bad.Check(model, &error));
  CHECK(error == "pose: the turn calibration must be all, jaw or none, not 'inner'");
}

}  // namespace
TEST_CASE("the stage's saved state, restored into another stage, goes on exactly: the warm start, the slopes, the counts") {
  const FaceModel3d& model = BuiltinFaceModel3d();
  Sequence s;
  AddSweep(&s, 60);
  AddHeld(&s, 40, false, 10);  // beyond the 35 deg limit: counted as excluded
  AddSweep(&s, 40);
  HeadPoseStageOptions options;
  HeadPoseStage first(model, options, kWidth, kHeight), second(model, options, kWidth, kHeight);
  auto track_of = [&](size_t f) {
    TrackResult track;
    track.success = true;
    track.landmarks = FrameLandmarks(model, s, f, true);
    return track;
  };
  for (size_t f = 0; f < 65; ++f) {
    TrackResult track = track_of(f);
    first.Process(FrameOf(f), &track);
  }
  const std::string state = first.SaveState();
  second.RestoreState(state);
  CHECK(second.SaveState() == state);
  CHECK(second.RunCounts() == first.RunCounts());
  for (size_t f = 65; f < s.yaw_deg.size(); ++f) {
    TrackResult a = track_of(f), b = track_of(f);
    first.Process(FrameOf(f), &a);
    second.Process(FrameOf(f), &b);
    REQUIRE(a.pose);
    REQUIRE(b.pose);
    CHECK(a.pose->euler == b.pose->euler);
    CHECK(a.pose->frontal == b.pose->frontal);
    CHECK(a.pose->iterations == b.pose->iterations);
  }
  CHECK(second.RunCounts() == first.RunCounts());
  CHECK(first.RunCounts()["excluded"] == 10);

  // Not its bytes: a data error. A stage that calibrates other points cannot take them either.
  HeadPoseStageOptions jaw = options;
  jaw.turn_calibration = "jaw";
  HeadPoseStage other(model, jaw, kWidth, kHeight);
  auto kind_of = [](HeadPoseStage* stage, const std::string& bytes) {
    try {
      stage->RestoreState(bytes);
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::kUsage;
  };
  CHECK(kind_of(&other, state) == ErrorKind::kData);
  CHECK(kind_of(&second, state.substr(0, state.size() - 3)) == ErrorKind::kData);
  CHECK(kind_of(&second, "") == ErrorKind::kData);
}

}  // namespace hemiface
