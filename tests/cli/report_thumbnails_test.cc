// The report's thumbnails kept as a run goes (cli/report_thumbnails.h): the keeper holds
// every frame PeakRows can pick, whatever the asymmetry does over time, within its memory
// bound; and a report cut from what it kept is the report cut from the input decoded again.

#include "cli/report_thumbnails.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "cli/report.h"
#include "framework/io/frames_table.h"
#include "framework/io/video_source.h"
#include "tests/support/test_support.h"

using namespace hemiface;
using namespace hemiface::cli;

namespace {

// A face's 68 landmarks: a ring of radius 12 px around (x, y).
Points Face(double x, double y) {
  Points p(68, 2);
  for (int i = 0; i < 68; ++i) p.row(i) << x + 12 * std::cos(i * 0.0924), y + 12 * std::sin(i * 0.0924);
  return p;
}

// The values of `n` frames of one pattern of procrustes_asym over time.
std::vector<double> Pattern(const std::string& kind, int n, std::mt19937* rng) {
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> v(static_cast<size_t>(n));
  double walk = 0;
  for (int i = 0; i < n; ++i) {
    walk += noise(*rng);
    double x = 0;
    if (kind == "random") x = noise(*rng);
    if (kind == "walk") x = walk;
    if (kind == "rising") x = i;
    if (kind == "falling") x = -i;
    if (kind == "constant") x = 1;  // ties everywhere: the earlier frame ranks first
    if (kind == "bursts") x = std::sin(i * 0.05) + 0.01 * noise(*rng);
    if (kind == "steps") x = std::floor(i / 37.0);
    v[static_cast<size_t>(i)] = x;
  }
  return v;
}

}  // namespace

TEST_CASE("the keeper holds every peak PeakRows picks, for any course of the asymmetry, in bounded memory") {
  const int n = 600;
  const int64_t gap = 25;
  std::mt19937 rng(20261217);
  for (const std::string kind : {"random", "walk", "rising", "falling", "constant", "bursts", "steps"}) {
    for (int trial = 0; trial < 3; ++trial) {
      CAPTURE(kind);
      CAPTURE(trial);
      const std::vector<double> values = Pattern(kind, n, &rng);
      ThumbnailKeeper keeper({{"procrustes_asym_px", "procrustes_asym"}}, gap);
      FramesTable table;
      table.value_columns = {"procrustes_asym"};
      table.values.resize(1);
      size_t most_kept = 0;
      for (int i = 0; i < n; ++i) {
        Frame frame;
        frame.index = i;
        frame.image = cv::Mat(120, 160, CV_8UC3, cv::Scalar(i % 256, i / 256, 7));
        TrackResult track;
        // Every 10th frame has no face; its value would be the highest.
        track.success = i % 10 != 3;
        if (track.success) track.landmarks = Landmarks::AllVisible(Face(40 + i % 80, 60));
        MeasureResult m;
        m.valid = track.success;
        const double v = track.success ? values[static_cast<size_t>(i)] : 1e9;
        if (m.valid) {
          m.values.push_back(0.0);
          m.values.push_back(v);
        }
        keeper.Consume(frame, track, {m});
        most_kept = std::max(most_kept, keeper.kept());
        table.frame.push_back(i);
        table.success.push_back(track.success);
        table.landmarks.push_back(track.success ? track.landmarks.points : Points());
        table.values[0].push_back(m.valid ? v : std::nan(""));
      }
      const std::vector<size_t> peaks = PeakRows(table, gap);
      REQUIRE(peaks.size() == static_cast<size_t>(kMaxThumbnails));
      for (size_t r : peaks) {
        CAPTURE(r);
        cv::Mat face;
        cv::Rect box;
        REQUIRE(keeper.Find(table.frame[r], table.landmarks[r], &face, &box));
        CHECK(box == ThumbnailBox(table.landmarks[r], 160, 120));
        CHECK(face.cols == 240);
        CHECK(face.at<cv::Vec3b>(0, 0)[0] == table.frame[r] % 256);
      }
      // What it keeps is the highest frames up to the one that completes 2 * kMaxThumbnails
      // frames a gap apart: those before it lie within a gap after one of at most 7 such.
      CHECK(most_kept <= static_cast<size_t>(7 * gap + 1));
      MESSAGE(kind << ": at most " << most_kept << " frames kept, " << keeper.kept() << " at the end");
    }
  }
}

TEST_CASE("past its memory bound the keeper drops the lowest frames; the report then decodes those") {
  // The pixels of one frame's box, kept as they are (narrower than a thumbnail).
  const cv::Rect kept_box = ThumbnailBox(Face(80, 60), 160, 120);
  REQUIRE(kept_box.width < kThumbnailWidth);
  const size_t one = kept_box.area() * 3;
  ThumbnailKeeper keeper({{"procrustes_asym"}}, 5, /*max_bytes=*/3 * one);
  for (int i = 0; i < 50; ++i) {
    Frame frame;
    frame.index = i;
    frame.image = cv::Mat(120, 160, CV_8UC3, cv::Scalar(i, 0, 0));
    TrackResult track;
    track.success = true;
    track.landmarks = Landmarks::AllVisible(Face(80, 60));
    MeasureResult m;
    m.valid = true;
    m.values.assign(1, static_cast<double>(i));  // rising: the last frames rank highest
    keeper.Consume(frame, track, {m});
    CHECK(keeper.bytes() <= 3 * one);
  }
  cv::Mat face;
  cv::Rect box;
  CHECK(keeper.Find(49, Face(80, 60), &face, &box));
  CHECK_FALSE(keeper.Find(30, Face(80, 60), &face, &box));
  CHECK(keeper.bytes() == 3 * one);
  CHECK_FALSE(keeper.Find(49, Face(20, 60), &face, &box));  // another box than the one kept
}

TEST_CASE("a box narrower than a thumbnail is kept as it is and scaled when found; a wider one scaled at once") {
  cv::Mat image(480, 640, CV_8UC3);
  cv::randu(image, 0, 256);
  for (const double radius : {12.0, 120.0}) {  // boxes 38 and 384 px wide
    CAPTURE(radius);
    Points face(68, 2);
    for (int i = 0; i < 68; ++i) face.row(i) << 320 + radius * std::cos(i * 0.0924), 240 + radius * std::sin(i * 0.0924);
    const cv::Rect expected_box = ThumbnailBox(face, image.cols, image.rows);
    ThumbnailKeeper keeper({{"procrustes_asym"}}, 5);
    Frame frame;
    frame.index = 0;
    frame.image = image.clone();
    TrackResult track;
    track.success = true;
    track.landmarks = Landmarks::AllVisible(face);
    MeasureResult m;
    m.valid = true;
    m.values.assign(1, 1.0);
    keeper.Consume(frame, track, {m});
    frame.image.setTo(cv::Scalar(0, 0, 0));  // the keeper holds its own copy
    CHECK(keeper.bytes() == (expected_box.width > kThumbnailWidth ? ThumbnailPixels(image, expected_box).total() * 3
                                                                 : expected_box.area() * 3));
    cv::Mat pixels;
    cv::Rect box;
    REQUIRE(keeper.Find(0, face, &pixels, &box));
    CHECK(box == expected_box);
    const cv::Mat want = ThumbnailPixels(image, expected_box);
    REQUIRE(pixels.size() == want.size());
    CHECK(cv::norm(pixels, want, cv::NORM_INF) == 0);
  }
}

TEST_CASE("a report cut from the kept frames is the report cut from the input decoded again") {
  const std::string dir = testing::FreshDir("cli_report_thumbnails");
  auto r = testing::RunHemiface("measure '" + testing::DemoVideo() + "' -q --out '" + dir + "/run'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  ReportResult decoded = WriteReport(dir + "/run");
  REQUIRE(decoded.thumbnails.size() == static_cast<size_t>(kMaxThumbnails));
  CHECK(decoded.thumbnails_kept == 0);
  std::vector<std::string> files;
  for (const std::string& t : decoded.thumbnails) files.push_back(testing::ReadTextFile(t));
  const std::string html = testing::ReadTextFile(dir + "/run/report.html");

  // The keeper shown the run's frames again, with its values and landmarks.
  const FramesTable table = ReadFramesCsv(dir + "/run/frames.csv");
  const auto column = std::find(table.value_columns.begin(), table.value_columns.end(), "procrustes_asym");
  REQUIRE(column != table.value_columns.end());
  const std::vector<double>& values = table.values[static_cast<size_t>(column - table.value_columns.begin())];
  auto source = OpenVideoSource(testing::DemoVideo(), VideoSourceOptions());
  ThumbnailKeeper keeper({{"procrustes_asym"}}, PeakGap(source->info().fps));
  Frame frame;
  for (size_t row = 0; source->Next(&frame); ++row) {
    REQUIRE(row < table.frame.size());
    TrackResult track;
    track.success = table.success[row];
    if (track.success) track.landmarks = Landmarks::AllVisible(table.landmarks[row]);
    MeasureResult m;
    m.valid = std::isfinite(values[row]);
    m.values.assign(1, values[row]);
    keeper.Consume(frame, track, {m});
  }
  for (const std::string& t : decoded.thumbnails) std::filesystem::remove(t);
  const ReportResult kept = WriteReport(dir + "/run", &keeper);
  CHECK(kept.thumbnails_kept == kMaxThumbnails);
  REQUIRE(kept.thumbnails == decoded.thumbnails);
  for (size_t k = 0; k < files.size(); ++k) CHECK(testing::ReadTextFile(kept.thumbnails[k]) == files[k]);
  CHECK(testing::ReadTextFile(dir + "/run/report.html") == html);
}
