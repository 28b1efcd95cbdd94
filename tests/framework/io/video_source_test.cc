#include "framework/io/video_source.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

ErrorKind KindOfOpening(const std::string& path, std::string* message) {
  try {
    OpenVideoSource(path, VideoSourceOptions());
  } catch (const Error& e) {
    *message = e.what();
    return e.kind();
  }
  *message = "opened";
  return ErrorKind::kUsage;
}

// An MJPG .avi of `frames` frames whose blue channel steps by `step` per frame.
std::string WriteTestVideo(const std::string& name, int frames, double fps, cv::Size size, int step) {
  const std::string path = testing::FreshDir(name) + "/v.avi";
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size);
  REQUIRE(writer.isOpened());
  for (int i = 0; i < frames; ++i) writer.write(cv::Mat(size, CV_8UC3, cv::Scalar(i * step, 0, 0)));
  return path;
}

}  // namespace

TEST_CASE("video file: frames in order with index / fps timestamps") {
  const std::string path = WriteTestVideo("video_source_video", 7, 20.0, cv::Size(64, 48), 30);
  auto source = OpenVideoSource(path, VideoSourceOptions());
  CHECK(source->info().kind == "video");
  CHECK(source->info().fps == doctest::Approx(20.0));
  CHECK(source->info().width == 64);
  Frame frame;
  int n = 0;
  while (source->Next(&frame)) {
    CHECK(frame.index == n);
    CHECK(frame.timestamp_s == doctest::Approx(n / 20.0));
    CHECK(frame.starts_sequence == (n == 0));
    CHECK(frame.image.cols == 64);
    ++n;
  }
  CHECK(n == 7);
}

TEST_CASE("image folder: a sequence by default, independent stills on request; broken images reported") {
  const std::string dir = testing::FreshDir("video_source_folder");
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  REQUIRE_FALSE(photo.empty());
  cv::imwrite(dir + "/b.jpg", photo);
  cv::imwrite(dir + "/a.png", photo);
  std::ofstream(dir + "/c.jpg") << "not an image";
  std::ofstream(dir + "/notes.txt") << "ignored";
  {
    auto source = OpenVideoSource(dir, VideoSourceOptions());
    CHECK(source->info().kind == "image_sequence");
    CHECK(source->info().expected_frames == 3);
    Frame frame;
    REQUIRE(source->Next(&frame));
    CHECK(frame.source_name == "a.png");
    CHECK(frame.starts_sequence);
    REQUIRE(source->Next(&frame));
    CHECK(frame.source_name == "b.jpg");
    CHECK_FALSE(frame.starts_sequence);
    CHECK(frame.timestamp_s == doctest::Approx(1 / 25.0));
    REQUIRE(source->Next(&frame));
    CHECK(frame.image.empty());
    CHECK(frame.decode_error.find("c.jpg") != std::string::npos);
    CHECK_FALSE(source->Next(&frame));
  }
  VideoSourceOptions stills;
  stills.stills = true;
  auto source = OpenVideoSource(dir, stills);
  Frame frame;
  source->Next(&frame);
  source->Next(&frame);
  CHECK(frame.starts_sequence);
}

TEST_CASE("missing, empty, non-video inputs and empty folders are input errors") {
  const std::string dir = testing::FreshDir("video_source_bad");
  std::string message;
  CHECK(KindOfOpening(dir + "/absent.mp4", &message) == ErrorKind::kInput);
  CHECK(message.find("does not exist") != std::string::npos);
  std::ofstream(dir + "/empty.mp4").flush();
  CHECK(KindOfOpening(dir + "/empty.mp4", &message) == ErrorKind::kInput);
  CHECK(message.find("empty file") != std::string::npos);
  std::ofstream(dir + "/text.mp4") << "this is not a video\n";
  CHECK(KindOfOpening(dir + "/text.mp4", &message) == ErrorKind::kInput);
  std::filesystem::create_directories(dir + "/nothing");
  CHECK(KindOfOpening(dir + "/nothing", &message) == ErrorKind::kInput);
  CHECK(message.find("holds no images") != std::string::npos);
  VideoSourceOptions bad;
  bad.folder_fps = 0;
  CHECK_FALSE(bad.Check(&message));
  CHECK(VideoSourceOptions().Check(&message));
}

TEST_CASE("landmark-only source: frames without images") {
  auto source = CreateLandmarkOnlySource("x.csv", {0.0, 0.5, 1.0});
  Frame frame;
  int n = 0;
  while (source->Next(&frame)) {
    CHECK(frame.image.empty());
    CHECK(frame.timestamp_s == 0.5 * n);
    ++n;
  }
  CHECK(n == 3);
  CHECK(source->info().fps == doctest::Approx(2.0));
}

TEST_CASE("prefetching gives the same frames in the same order, and stops early cleanly") {
  const std::string path = WriteTestVideo("video_source_prefetch", 30, 25.0, cv::Size(32, 32), 8);
  auto plain = OpenVideoSource(path, VideoSourceOptions());
  auto prefetched = CreatePrefetchingSource(OpenVideoSource(path, VideoSourceOptions()), 3);
  CHECK(prefetched->info().expected_frames == plain->info().expected_frames);
  Frame a, b;
  int n = 0;
  while (plain->Next(&a)) {
    REQUIRE(prefetched->Next(&b));
    CHECK(a.index == b.index);
    CHECK(cv::norm(a.image, b.image, cv::NORM_INF) == 0);
    ++n;
  }
  CHECK(n == 30);
  CHECK_FALSE(prefetched->Next(&b));
  auto abandoned = CreatePrefetchingSource(OpenVideoSource(path, VideoSourceOptions()), 2);
  REQUIRE(abandoned->Next(&b));  // destroyed while its thread waits on a full queue
}

TEST_CASE("Skip passes over frames: the next frame given out is the one after them") {
  const std::string path = WriteTestVideo("video_source_skip", 9, 20.0, cv::Size(64, 48), 25);
  for (const bool from_folder : {false, true}) {
    std::string input = path;
    if (from_folder) {  // the default Skip (Next) of a source without a cheaper way
      input = testing::FreshDir("video_source_skip_folder");
      auto all = OpenVideoSource(path, VideoSourceOptions());
      Frame f;
      while (all->Next(&f)) cv::imwrite(input + "/frame_" + std::to_string(f.index) + ".png", f.image);
    }
    auto source = OpenVideoSource(input, VideoSourceOptions());
    Frame frame;
    CHECK(source->Skip());  // the first frame, decoded when the video was opened
    CHECK(source->Skip());
    REQUIRE(source->Next(&frame));
    CHECK(frame.index == 2);
    CHECK(frame.image.at<cv::Vec3b>(10, 10)[0] == doctest::Approx(50).epsilon(0.1));
    for (int k = 3; k < 8; ++k) CHECK(source->Skip());
    REQUIRE(source->Next(&frame));
    CHECK(frame.index == 8);
    CHECK_FALSE(source->Skip());  // the end
    CHECK_FALSE(source->Next(&frame));
  }
}
