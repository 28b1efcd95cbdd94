#include "backends/dlib/dlib_tracker.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/geometry/procrustes.h"
#include "framework/phantom/phantom_2d.h"
#include "framework/stats/descriptive.h"
#include "framework/training/asymmetric_augment.h"
#include "framework/util/errors.h"
#include "measures/procrustes_asymmetry.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

Frame Still(const cv::Mat& image) {
  Frame f;
  f.image = image;
  f.starts_sequence = true;
  return f;
}

ErrorKind KindOfCreating(const DlibTrackerOptions& options, std::string* message) {
  try {
    CreateDlibTracker(options);
  } catch (const Error& e) {
    *message = e.what();
    return e.kind();
  }
  *message = "created";
  return ErrorKind::kUsage;
}

// The tracker is slow to load (a 100 MB model): one instance for the whole file.
Tracker& SharedTracker() {
  static std::unique_ptr<Tracker> tracker = CreateDlibTracker(DlibTrackerOptions());
  return *tracker;
}

}  // namespace

TEST_CASE("defaults pass Check; bad options name the field") {
  std::string error;
  CHECK(DlibTrackerOptions().Check(&error));
  DlibTrackerOptions bad;
  bad.face = "biggest";
  CHECK_FALSE(bad.Check(&error));
  CHECK(error.find("face must be one of") != std::string::npos);
  bad = DlibTrackerOptions();
  bad.verify_interval = 0;
  CHECK_FALSE(bad.Check(&error));
  CHECK(error.find("verify_interval") != std::string::npos);
  bad = DlibTrackerOptions();
  bad.box_samples = 3;
  CHECK_FALSE(bad.Check(&error));
  CHECK(error == "dlib: box_samples must be 1, 5 or 7, got 3");
}

TEST_CASE("a missing or corrupt model is a model error") {
  std::string message;
  DlibTrackerOptions missing;
  missing.model_path = "/nonexistent/model.dat";
  CHECK(KindOfCreating(missing, &message) == ErrorKind::kModel);
  CHECK(message.find("does not exist") != std::string::npos);
  const std::string corrupt = testing::FreshDir("dlib_corrupt") + "/model.dat";
  std::ofstream(corrupt) << "this is not a shape predictor";
  DlibTrackerOptions bad;
  bad.model_path = corrupt;
  CHECK(KindOfCreating(bad, &message) == ErrorKind::kModel);
  CHECK(message.find("is not a dlib shape predictor") != std::string::npos);
}

TEST_CASE("the real photo: 68 landmarks on the face, subject's right eye on the image's left") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  REQUIRE_FALSE(photo.empty());
  const TrackResult r = SharedTracker().Track(Still(photo));
  REQUIRE(r.success);
  REQUIRE(r.landmarks.size() == 68);
  CHECK(r.confidence > 0.5);
  // The face in the 512x600 photo spans about x 170-375, y 150-335.
  for (int i = 0; i < 68; ++i) {
    CHECK(r.landmarks.points(i, 0) > 150);
    CHECK(r.landmarks.points(i, 0) < 400);
    CHECK(r.landmarks.points(i, 1) > 130);
    CHECK(r.landmarks.points(i, 1) < 360);
  }
  CHECK(r.landmarks.points(36, 0) < r.landmarks.points(45, 0));
  // The recorded output for this photo (a regression check; RMS under 2 px after alignment).
  CHECK(AlignProcrustes(r.landmarks.points, testing::RealFace68()).rms < 2.0);
}

TEST_CASE("no face: success = 0 with a message, and the next face is found again") {
  const cv::Mat grey(360, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  const TrackResult none = SharedTracker().Track(Still(grey));
  CHECK_FALSE(none.success);
  CHECK(none.message == "no face detected");
  CHECK(none.landmarks.size() == 0);
  Frame continuing = Still(grey);
  continuing.starts_sequence = false;
  CHECK_FALSE(SharedTracker().Track(continuing).success);
  CHECK(SharedTracker().Track(Still(cv::imread(testing::GraceHopperPhoto()))).success);
  Frame empty;
  CHECK(SharedTracker().Track(empty).message == "no image to track");
}

TEST_CASE("two faces: the policy chooses which one") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  cv::Mat small;
  cv::resize(photo, small, cv::Size(), 0.7, 0.7, cv::INTER_AREA);
  cv::Mat canvas(600, 512 + 360, CV_8UC3, cv::Scalar(90, 90, 90));
  small.copyTo(canvas(cv::Rect(0, 0, small.cols, small.rows)));
  photo.copyTo(canvas(cv::Rect(360, 0, 512, 600)));
  const TrackResult largest = SharedTracker().Track(Still(canvas));
  REQUIRE(largest.success);
  CHECK(largest.landmarks.points(30, 0) > 500);  // the full-size face on the right
  DlibTrackerOptions leftmost_options;
  leftmost_options.face = "leftmost";
  auto leftmost = CreateDlibTracker(leftmost_options);
  const TrackResult left = leftmost->Track(Still(canvas));
  REQUIRE(left.success);
  CHECK(left.landmarks.points(30, 0) < 300);
}

TEST_CASE("tracking follows a moving face frame to frame") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  Tracker& tracker = SharedTracker();
  double previous_x = -1;
  for (int step = 0; step < 25; ++step) {
    cv::Mat canvas(600, 700, CV_8UC3, cv::Scalar(100, 100, 100));
    photo.copyTo(canvas(cv::Rect(4 * step, 0, 512, 600)));
    Frame frame = Still(canvas);
    frame.index = step;
    frame.starts_sequence = step == 0;
    const TrackResult r = tracker.Track(frame);
    REQUIRE(r.success);
    const double x = r.landmarks.points.col(0).mean();
    if (previous_x >= 0) CHECK(x - previous_x == doctest::Approx(4.0).epsilon(0.5));
    previous_x = x;
  }
}

namespace {

// RMS over frames and points of the landmarks' deviation from their mean, once each frame's
// known shift is taken off: what the tracker adds to a face that only moves.
double JitterOnSubpixelShifts(Tracker& tracker) {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  std::vector<Points> unshifted;
  for (int step = 0; step < 30; ++step) {
    const double dx = 0.13 * step, dy = 0.07 * step;
    cv::Mat frame;
    cv::warpAffine(photo, frame, cv::Matx23d(1, 0, dx, 0, 1, dy), photo.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    Frame f = Still(frame);
    f.index = step;
    f.starts_sequence = step == 0;
    const TrackResult r = tracker.Track(f);
    REQUIRE(r.success);
    unshifted.push_back(r.landmarks.points.rowwise() - Eigen::RowVector2d(dx, dy));
  }
  Points mean = Points::Zero(68, 2);
  for (const Points& p : unshifted) mean += p / static_cast<double>(unshifted.size());
  double sum = 0;
  for (const Points& p : unshifted) sum += (p - mean).rowwise().squaredNorm().sum();
  return std::sqrt(sum / (68.0 * static_cast<double>(unshifted.size())));
}

}  // namespace

TEST_CASE("the box ensemble: close to the single box's landmarks, and steadier as the face moves by sub-pixel steps") {
  DlibTrackerOptions options;
  options.box_samples = 7;
  auto ensemble = CreateDlibTracker(options);
  CHECK(ensemble->Describe()["box_samples"] == 7);
  CHECK(SharedTracker().Describe()["box_samples"] == 1);
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  const TrackResult one = SharedTracker().Track(Still(photo));
  const TrackResult seven = ensemble->Track(Still(photo));
  REQUIRE(one.success);
  REQUIRE(seven.success);
  const double apart = std::sqrt((one.landmarks.points - seven.landmarks.points).rowwise().squaredNorm().mean());
  MESSAGE("7-box and single-box landmarks of the photo: " << apart << " px RMS apart");
  CHECK(apart < 3.0);  // measured 2.2: about what one box moves with a sub-pixel shift (below)
  CHECK(AlignProcrustes(seven.landmarks.points, testing::RealFace68()).rms < 2.0);
  const double jitter_one = JitterOnSubpixelShifts(SharedTracker());
  const double jitter_seven = JitterOnSubpixelShifts(*ensemble);
  MESSAGE("landmark jitter on sub-pixel shifts: single box " << jitter_one << " px, 7 boxes " << jitter_seven << " px");
  CHECK(jitter_seven < jitter_one);
}

namespace {

// How far the landmarks of the mirrored photo are from the photo's landmarks mirrored (RMS,
// px): 0 for a mirror-equivariant tracker given mirrored boxes. Each photo is tracked as a
// still and then as a second frame, from its own landmarks, the second frame's points taken.
double MirrorDisagreement(Tracker& tracker, const cv::Mat& photo, const cv::Mat& flipped) {
  auto track_twice = [&](const cv::Mat& image) {
    REQUIRE(tracker.Track(Still(image)).success);
    Frame again;
    again.image = image;
    again.index = 1;
    const TrackResult r = tracker.Track(again);
    REQUIRE(r.success);
    return r.landmarks.points;
  };
  const Points p = track_twice(photo), q = track_twice(flipped);
  return std::sqrt((q - MirroredLandmarks(p, photo.cols, LandmarkScheme::IBug68())).rowwise().squaredNorm().mean());
}

}  // namespace

TEST_CASE("mirror averaging: the mirrored photo gives nearly the mirrored landmarks, and the single predictor does not") {
  DlibTrackerOptions options;
  options.mirror = true;
  auto averaged = CreateDlibTracker(options);
  CHECK(averaged->Describe()["mirror"] == true);
  CHECK(SharedTracker().Describe()["mirror"] == false);
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  cv::Mat flipped;
  cv::flip(photo, flipped, 1);
  const double plain = MirrorDisagreement(SharedTracker(), photo, flipped);
  const double mirror = MirrorDisagreement(*averaged, photo, flipped);
  MESSAGE("mirrored photo against mirrored landmarks: single predictor " << plain << " px RMS, mirror-averaged " << mirror);
  CHECK(mirror < 0.5 * plain);
  // Still the photo's face: the average is near the single predictor's landmarks.
  const TrackResult one = SharedTracker().Track(Still(photo));
  const TrackResult both = averaged->Track(Still(photo));
  REQUIRE(both.success);
  const double apart = std::sqrt((one.landmarks.points - both.landmarks.points).rowwise().squaredNorm().mean());
  MESSAGE("mirror-averaged and single-predictor landmarks of the photo: " << apart << " px RMS apart");
  // Measured 3.5 against a disagreement of 5.5: the average lies between the predictor's two
  // readings (a point taken back to the wrong partner would be tens of pixels off).
  CHECK(apart < plain);
}

namespace {

struct PhantomReading {
  double pearson = 0, slope = 0;  // of procrustes_asym on the injected asymmetry
  int frames = 0;                 // with a face
};

// The default 2-D phantom of the Grace Hopper photo (`hemiface phantom`'s, its frames as
// rendered, not encoded; every second frame, 175 of 350) tracked as a video by each tracker;
// the truth reads slope 1.76 on it.
std::vector<PhantomReading> ReadPhantom(const std::vector<Tracker*>& trackers) {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  const PhantomRenderer renderer(photo, testing::RealFace68());
  const PhantomScript script = ParsePhantomScript(kDefaultPhantomScript, "default");
  const auto measure = CreateProcrustesAsymmetry(ProcrustesAsymmetryOptions(), LandmarkScheme::IBug68());
  const std::vector<std::string> columns = measure->ColumnNames();
  const size_t column = static_cast<size_t>(std::find(columns.begin(), columns.end(), "procrustes_asym") - columns.begin());
  std::vector<std::vector<double>> injected(trackers.size()), measured(trackers.size());
  for (int64_t k = 0; k < script.FrameCount(); k += 2) {
    const PhantomState state = PhantomStateAt(script, k);
    Frame frame;
    frame.index = k / 2;
    frame.image = renderer.Render(state);
    frame.starts_sequence = k == 0;
    for (size_t t = 0; t < trackers.size(); ++t) {
      const TrackResult r = trackers[t]->Track(frame);
      if (!r.success) continue;
      injected[t].push_back(renderer.InjectedAsymmetry(state));
      measured[t].push_back(measure->Compute(frame, r).values[column]);
    }
  }
  std::vector<PhantomReading> readings;
  for (size_t t = 0; t < trackers.size(); ++t)
    readings.push_back({PearsonCorrelation(injected[t], measured[t]), LeastSquaresSlope(injected[t], measured[t]),
                        static_cast<int>(injected[t].size())});
  return readings;
}

}  // namespace

TEST_CASE("chimeric faces: the default phantom's one-sided expressions are read more fully than by the single predictor") {
  DlibTrackerOptions options;
  options.chimeric = true;
  const auto chimeric = CreateDlibTracker(options);
  CHECK(chimeric->Describe()["chimeric"] == true);
  CHECK(SharedTracker().Describe()["chimeric"] == false);
  const auto single = CreateDlibTracker(DlibTrackerOptions());
  const std::vector<PhantomReading> read = ReadPhantom({single.get(), chimeric.get()});
  const PhantomReading& plain = read[0];
  const PhantomReading& chimeras = read[1];
  MESSAGE("Grace Hopper's phantom, Pearson and slope of procrustes_asym on the injected asymmetry: single predictor "
          << plain.pearson << ", " << plain.slope << "; chimeric " << chimeras.pearson << ", " << chimeras.slope << " ("
          << plain.frames << " and " << chimeras.frames << " frames with a face)");
  CHECK(plain.frames == 175);
  CHECK(chimeras.frames == 175);
  // Measured 0.34, 0.25 against 0.64, 0.55 (all 350 frames, `hemiface_asymmetric_refine_bench
  // --chimeric 0|1`: 0.37, 0.28 against 0.64, 0.51). Issue 18's bars (Pearson 0.9, slope 60%
  // of the truth's 1.76) are not met by either.
  CHECK(chimeras.pearson > plain.pearson + 0.15);
  CHECK(chimeras.slope > 1.4 * plain.slope);
  // Still the photo's face: a still's points are near the single predictor's.
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  const TrackResult one = SharedTracker().Track(Still(photo)), two = chimeric->Track(Still(photo));
  REQUIRE(two.success);
  const double apart = std::sqrt((one.landmarks.points - two.landmarks.points).rowwise().squaredNorm().mean());
  MESSAGE("chimeric and single-predictor landmarks of the photo: " << apart << " px RMS apart");
  CHECK(apart < 5);
}

TEST_CASE("the face leaves and comes back: frames without it are success = 0 at once") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  const cv::Mat grey(600, 512, CV_8UC3, cv::Scalar(128, 128, 128));
  Tracker& tracker = SharedTracker();
  std::vector<bool> success;
  for (int i = 0; i < 30; ++i) {
    // Frames 0-9 and 18-29 show the face; 10-17 are empty (no verify_interval wait: the
    // appearance check sends the tracker to the detector on the first empty frame).
    Frame frame = Still(i >= 10 && i < 18 ? grey : photo);
    frame.index = i;
    frame.starts_sequence = i == 0;
    const TrackResult r = tracker.Track(frame);
    success.push_back(r.success);
    if (i == 10) CHECK(r.message.find("no face detected") == 0);
  }
  for (int i = 0; i < 30; ++i) {
    CAPTURE(i);
    CHECK(success[static_cast<size_t>(i)] == !(i >= 10 && i < 18));
  }
}

TEST_CASE("a cut to another position is followed at once") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  Tracker& tracker = SharedTracker();
  for (int i = 0; i < 12; ++i) {
    cv::Mat canvas(600, 1100, CV_8UC3, cv::Scalar(100, 100, 100));
    const int x = i < 6 ? 0 : 560;  // the face jumps 560 px at frame 6
    photo.copyTo(canvas(cv::Rect(x, 0, 512, 600)));
    Frame frame = Still(canvas);
    frame.index = i;
    frame.starts_sequence = i == 0;
    const TrackResult r = tracker.Track(frame);
    CAPTURE(i);
    REQUIRE(r.success);
    CHECK(std::abs(r.landmarks.points(30, 0) - (x + 266)) < 20);
  }
}

TEST_CASE("a saved state restored into a new tracker tracks on exactly as the tracker it came from") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  auto frame_at = [&](int step) {
    cv::Mat canvas(600, 700, CV_8UC3, cv::Scalar(100, 100, 100));
    photo.copyTo(canvas(cv::Rect(3 * step, 0, 512, 600)));
    Frame frame = Still(canvas);
    frame.index = step;
    frame.starts_sequence = step == 0;
    return frame;
  };
  const std::unique_ptr<Tracker> first = CreateDlibTracker(DlibTrackerOptions());
  // 13 frames: a detection, then tracking with one confirmation (every 10 frames) behind it.
  for (int step = 0; step <= 12; ++step) REQUIRE(first->Track(frame_at(step)).success);
  const std::optional<std::string> state = first->SaveState();
  REQUIRE(state.has_value());
  const std::unique_ptr<Tracker> second = CreateDlibTracker(DlibTrackerOptions());
  second->RestoreState(*state);
  CHECK(second->SaveState() == state);
  CHECK(second->Describe() == first->Describe());  // the run counts came along
  for (int step = 13; step < 30; ++step) {
    const TrackResult a = first->Track(frame_at(step)), b = second->Track(frame_at(step));
    REQUIRE(a.success);
    REQUIRE(b.success);
    CHECK((a.landmarks.points - b.landmarks.points).cwiseAbs().maxCoeff() == 0.0);
    CHECK(a.confidence == b.confidence);
  }
  CHECK(second->Describe() == first->Describe());
  // A fresh tracker detects at frame 13 instead, and arrives elsewhere.
  const std::unique_ptr<Tracker> fresh = CreateDlibTracker(DlibTrackerOptions());
  Frame thirteenth = frame_at(13);
  const TrackResult detected = fresh->Track(thirteenth);
  CHECK(detected.success);
  CHECK(fresh->Describe()["run_counts"] != second->Describe()["run_counts"]);

  // Bytes it did not write: a data error, naming the state.
  auto kind_of_restoring = [&](const std::string& bytes, std::string* message) {
    try {
      fresh->RestoreState(bytes);
    } catch (const Error& e) {
      *message = e.what();
      return e.kind();
    }
    *message = "restored";
    return ErrorKind::kUsage;
  };
  std::string message;
  CHECK(kind_of_restoring("", &message) == ErrorKind::kData);
  CHECK(message.find("dlib tracker state") != std::string::npos);
  CHECK(kind_of_restoring(state->substr(0, state->size() / 2), &message) == ErrorKind::kData);
  CHECK(kind_of_restoring(*state + "x", &message) == ErrorKind::kData);
  CHECK(message.find("left over") != std::string::npos);
}
