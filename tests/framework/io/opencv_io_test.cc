#include "framework/io/opencv_io.h"

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "tests/support/test_support.h"

using namespace hemiface;
namespace fs = std::filesystem;

namespace {

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// The output of `command` (run through the shell).
std::string OutputOf(const std::string& command) {
  std::string text;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof(buffer), pipe)) > 0;) text.append(buffer, n);
  pclose(pipe);
  return text;
}

}  // namespace

TEST_CASE("the module is the build tree's lib/hemiface/libhemiface_opencv_io.so") {
  CHECK(OpenCvIoModulePath() == fs::path(testing::BinaryDir() + "/lib/hemiface/libhemiface_opencv_io.so").lexically_normal().string());
}

TEST_CASE("the capture API numbers and the fourcc are OpenCV's") {
  CHECK(kVideoApiFfmpeg == cv::CAP_FFMPEG);
  CHECK(kVideoApiOpencvMjpeg == cv::CAP_OPENCV_MJPEG);
  CHECK(kVideoWriterQuality == cv::VIDEOWRITER_PROP_QUALITY);
  CHECK(VideoFourcc('m', 'p', '4', 'v') == cv::VideoWriter::fourcc('m', 'p', '4', 'v'));
  CHECK(VideoFourcc('F', 'F', 'V', '1') == cv::VideoWriter::fourcc('F', 'F', 'V', '1'));
}

TEST_CASE("images read, written and encoded as OpenCV's own calls do") {
  const std::string dir = testing::FreshDir("image_files");
  const std::string photo = testing::GraceHopperPhoto();
  const cv::Mat ours = ReadImageFile(photo);
  REQUIRE_FALSE(ours.empty());
  CHECK(SamePixels(ours, cv::imread(photo, cv::IMREAD_COLOR)));

  const std::string png = dir + "/copy.png";
  REQUIRE(WriteImageFile(png, ours));
  CHECK(SamePixels(cv::imread(png, cv::IMREAD_COLOR), ours));
  const std::string jpeg = dir + "/copy.jpg";
  REQUIRE(WriteImageFile(jpeg, ours, {cv::IMWRITE_JPEG_QUALITY, 80}));
  std::vector<unsigned char> opencv_bytes;
  REQUIRE(cv::imencode(".jpg", ours, opencv_bytes, {cv::IMWRITE_JPEG_QUALITY, 80}));
  CHECK(SamePixels(cv::imread(jpeg, cv::IMREAD_COLOR), cv::imdecode(opencv_bytes, cv::IMREAD_COLOR)));

  std::vector<unsigned char> bytes;
  REQUIRE(EncodeImageFile(".png", ours, &bytes));
  REQUIRE(cv::imencode(".png", ours, opencv_bytes));
  CHECK(bytes == opencv_bytes);

  // Failures are values, not exceptions.
  CHECK(ReadImageFile(dir + "/absent.png").empty());
  CHECK_FALSE(WriteImageFile(dir + "/no_such_folder/x.png", ours));
  CHECK_FALSE(WriteImageFile(dir + "/x.unknown_extension", ours));
  CHECK_FALSE(EncodeImageFile(".unknown_extension", ours, &bytes));
}

TEST_CASE("a video written frame by frame reads back with its frames") {
  const std::string path = testing::FreshDir("image_files_video") + "/video.avi";
  const cv::Size size(64, 48);
  {
    std::unique_ptr<VideoFileWriter> writer = OpenVideoFileWriter(path, kVideoApiFfmpeg, VideoFourcc('F', 'F', 'V', '1'), 25, size);
    REQUIRE(writer);
    for (int i = 0; i < 5; ++i) writer->Write(cv::Mat(size, CV_8UC3, cv::Scalar(40 * i, 20, 200 - 30 * i)));
    writer->Close();
    writer->Write(cv::Mat(size, CV_8UC3));  // after Close: nothing
  }
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  REQUIRE(capture.isOpened());
  int frames = 0;
  for (cv::Mat frame; capture.read(frame); ++frames) CHECK(frame.size() == size);
  CHECK(frames == 5);
  CHECK_FALSE(OpenVideoFileWriter(testing::FreshDir("image_files_video") + "/no_such_folder/v.avi", kVideoApiFfmpeg,
                                  VideoFourcc('F', 'F', 'V', '1'), 25, size));
}

TEST_CASE("the CLI links neither module; a run that reads no image file needs none, the others say it is missing") {
  const std::string libraries = OutputOf("ldd " + testing::Quote(testing::HemifaceBinary()));
  REQUIRE(libraries.find("libopencv_core") != std::string::npos);
  CHECK(libraries.find("libopencv_imgcodecs") == std::string::npos);
  CHECK(libraries.find("libopencv_videoio") == std::string::npos);

  // A few frames of the photo as a video.
  const std::string dir = testing::FreshDir("image_files_cli");
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto(), cv::IMREAD_COLOR);
  REQUIRE_FALSE(photo.empty());
  {
    cv::VideoWriter writer(dir + "/face.avi", cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 25, photo.size());
    REQUIRE(writer.isOpened());
    for (int i = 0; i < 3; ++i) writer.write(photo);
  }
  const std::string missing = "HEMIFACE_OPENCV_IO_MODULE=" + dir + "/absent.so";
  const testing::CommandResult run = testing::RunHemiface(
      "measure " + testing::Quote(dir + "/face.avi") + " --out " + testing::Quote(dir + "/run") + " --quiet --no-report", missing);
  INFO(run.output);
  CHECK(run.exit_code == 0);
  CHECK(testing::CsvRows(dir + "/run/frames.csv") == 3);

  fs::create_directories(dir + "/photos");
  fs::copy_file(testing::GraceHopperPhoto(), dir + "/photos/a.jpg");
  const testing::CommandResult folder = testing::RunHemiface(
      "measure " + testing::Quote(dir + "/photos") + " --out " + testing::Quote(dir + "/folder") + " --quiet --no-report", missing);
  INFO(folder.output);
  CHECK(folder.exit_code == 1);
  CHECK(folder.output.find("hemiface: internal error: cannot load hemiface's module for image and video files, "
                           "libhemiface_opencv_io.so: " + dir + "/absent.so") == 0);
  CHECK(folder.output.find("set HEMIFACE_OPENCV_IO_MODULE to its path\n") != std::string::npos);
  CHECK(std::count(folder.output.begin(), folder.output.end(), '\n') == 1);
}
