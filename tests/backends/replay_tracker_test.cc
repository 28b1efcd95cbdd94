#include "backends/replay/replay_tracker.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "framework/io/pts_io.h"
#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

std::string Header(int n, const std::string& prefix = "frame,timestamp,success,confidence") {
  std::string h = prefix;
  for (int i = 0; i < n; ++i) h += ",x_" + std::to_string(i);
  for (int i = 0; i < n; ++i) h += ",y_" + std::to_string(i);
  return h + "\n";
}

std::string Row(int frame, bool success, const Points& p, const std::string& separator = ",") {
  std::ostringstream row;
  row << frame << separator << frame * 0.04 << separator << (success ? 1 : 0) << separator << (success ? 0.9 : 0);
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < p.rows(); ++i) {
      row << separator;
      if (success) row << p(i, c);
    }
  return row.str() + "\n";
}

std::unique_ptr<Tracker> Replay(const std::string& path) {
  ReplayTrackerOptions options;
  options.landmarks_path = path;
  return CreateReplayTracker(options);
}

Frame FrameAt(int index) {
  Frame f;
  f.index = index;
  return f;
}

std::string DataError(const std::string& path, int frames = 3) {
  try {
    auto tracker = Replay(path);
    for (int i = 0; i < frames; ++i) tracker->Track(FrameAt(i));
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kData);
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("replay of a frames.csv gives back the landmarks, success flags and confidence") {
  const std::string path = testing::FreshDir("replay_csv") + "/frames.csv";
  const Points face = testing::RealFace68();
  std::ofstream(path) << Header(68) << Row(0, true, face) << Row(1, false, face) << Row(2, true, face * 1.01);
  auto tracker = Replay(path);
  CHECK(tracker->scheme().num_points == 68);
  TrackResult r0 = tracker->Track(FrameAt(0));
  REQUIRE(r0.success);
  CHECK(r0.confidence == doctest::Approx(0.9));
  CHECK((r0.landmarks.points - face).cwiseAbs().maxCoeff() < 1e-9);
  CHECK_FALSE(tracker->Track(FrameAt(1)).success);
  CHECK(tracker->Track(FrameAt(2)).landmarks.points(0, 0) == doctest::Approx(face(0, 0) * 1.01));
  const TrackResult beyond = tracker->Track(FrameAt(3));
  CHECK_FALSE(beyond.success);
  CHECK(beyond.message.find("no landmarks for this frame") != std::string::npos);
  CHECK(ReadReplayTimestamps(path) == std::vector<double>{0.0, 0.04, 0.08});
}

TEST_CASE("replay of an OpenFace CSV: ', ' separators, 1-based frames, other faces skipped") {
  const std::string path = testing::FreshDir("replay_openface") + "/openface.csv";
  const Points face = testing::RealFace68();
  std::string header = Header(68, "frame, face_id, timestamp, confidence, success");
  // OpenFace orders columns differently; write rows to match this header.
  std::ostringstream rows;
  for (int frame = 1; frame <= 2; ++frame) {
    for (int face_id = 0; face_id <= 1; ++face_id) {
      rows << frame << ", " << face_id << ", " << (frame - 1) * 0.04 << ", 0.98, 1";
      for (int c = 0; c < 2; ++c)
        for (int i = 0; i < 68; ++i) rows << ", " << face(i, c) + face_id * 100;
      rows << "\n";
    }
  }
  std::ofstream(path) << header << rows.str();
  auto tracker = Replay(path);
  const TrackResult r = tracker->Track(FrameAt(0));
  REQUIRE(r.success);
  CHECK(r.landmarks.points(5, 0) == doctest::Approx(face(5, 0)));
  CHECK(tracker->Track(FrameAt(1)).success);
  CHECK(ReadReplayTimestamps(path).size() == 2);
}

TEST_CASE("replay of a .pts folder, by order or by image name") {
  const std::string dir = testing::FreshDir("replay_pts");
  const Points face = testing::RealFace68();
  WritePts(dir + "/img_a.pts", face);
  WritePts(dir + "/img_b.pts", face * 2.0);
  auto tracker = Replay(dir);
  CHECK(tracker->Track(FrameAt(1)).landmarks.points(3, 1) == doctest::Approx(face(3, 1) * 2));
  Frame named = FrameAt(0);
  named.source_name = "img_b.jpg";
  CHECK(tracker->Track(named).landmarks.points(3, 1) == doctest::Approx(face(3, 1) * 2));
  named.source_name = "img_c.jpg";
  const TrackResult missing = tracker->Track(named);
  CHECK_FALSE(missing.success);
  CHECK(missing.message.find("img_c.pts") != std::string::npos);
}

TEST_CASE("bad replay files are data errors naming the line and the problem") {
  const std::string dir = testing::FreshDir("replay_bad");
  const Points face = testing::RealFace68();
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  std::string h = Header(68);
  CHECK(DataError(write("no_success.csv", Header(68, "frame,timestamp,confidence") + "0,0,1\n")).find("lacks column 'success'") != std::string::npos);
  CHECK(DataError(write("few_points.csv", Header(5))).find("has 5 landmark columns") != std::string::npos);
  CHECK(DataError(write("order.csv", h + Row(0, true, face) + Row(2, true, face))).find("rows must be in order") != std::string::npos);
  Points with_nan = face;
  with_nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  const std::string nan_row = Row(0, true, with_nan);
  CHECK(DataError(write("nan.csv", h + nan_row)).find("line 2: landmark 0") != std::string::npos);
  std::string short_row = Row(0, true, face);
  short_row = short_row.substr(0, short_row.rfind(',')) + "\n";
  CHECK(DataError(write("short.csv", h + short_row)).find("fields; the header has") != std::string::npos);
  CHECK(DataError(write("success.csv", h + Row(0, true, face).replace(4, 1, "7"))).find("success must be 0 or 1") != std::string::npos);
  std::filesystem::create_directories(dir + "/no_pts");
  CHECK(DataError(dir + "/no_pts").find("holds no .pts") != std::string::npos);
  try {
    Replay(dir + "/absent.csv");
    CHECK(false);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kInput);
  }
  ReplayTrackerOptions none;
  std::string error;
  CHECK_FALSE(none.Check(&error));
  CHECK(error.find("--landmarks is required") != std::string::npos);
}
