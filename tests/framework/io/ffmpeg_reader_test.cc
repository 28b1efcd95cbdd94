#include "framework/io/ffmpeg_reader.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

using namespace hemiface;
using hemiface::testing::Quote;

namespace {

void Shell(const std::string& command) { REQUIRE_MESSAGE(std::system(command.c_str()) == 0, command); }

// A video made by the ffmpeg program from `input` (its arguments) and `output` (codec
// options), into the test's folder.
std::string Encode(const std::string& name, const std::string& input, const std::string& output) {
  static const std::string dir = hemiface::testing::FreshDir("ffmpeg_reader");
  const std::string path = dir + "/" + name;
  Shell("ffmpeg -nostdin -y -loglevel error " + input + " " + output + " " + Quote(path));
  return path;
}

// Moving colour bars and gradients, 50 frames (with libx264's B-frames the decoder holds
// frames back until the end, which the reader must drain).
const std::string kPattern = "-f lavfi -i testsrc2=size=321x241:rate=25:duration=2";

struct Compared {
  int frames = 0;
  int identical = 0;
};

// Every frame of `path` from FfmpegReader (on `threads` threads; 0: its default) and from
// OpenCV's FFmpeg reader; with `grab_every` > 0 every such frame is passed over with Grab (and
// OpenCV's grab).
Compared CompareWithOpenCv(const std::string& path, int grab_every = 0, int max_frames = 1 << 30, int threads = 0) {
  auto reader = FfmpegReader::Open(path, threads);
  REQUIRE(reader);
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  REQUIRE(capture.isOpened());
  CHECK(reader->fps() == capture.get(cv::CAP_PROP_FPS));
  CHECK(static_cast<double>(reader->frame_count()) == capture.get(cv::CAP_PROP_FRAME_COUNT));
  CHECK(reader->width() == capture.get(cv::CAP_PROP_FRAME_WIDTH));
  CHECK(reader->height() == capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  Compared result;
  for (int i = 0; i < max_frames; ++i) {
    if (grab_every > 0 && i % grab_every == grab_every - 1) {
      const bool ours = reader->Grab(), theirs = capture.grab();
      REQUIRE(ours == theirs);
      if (!ours) break;
      continue;
    }
    cv::Mat ours, theirs;
    const bool read_ours = reader->Read(&ours), read_theirs = capture.read(theirs);
    REQUIRE_MESSAGE(read_ours == read_theirs, path << " frame " << i);
    if (!read_ours) break;
    ++result.frames;
    REQUIRE(ours.type() == CV_8UC3);
    REQUIRE(ours.size() == theirs.size());
    if (cv::norm(ours, theirs, cv::NORM_INF) == 0) ++result.identical;
  }
  return result;
}

}  // namespace

TEST_CASE("the frames, frame rate, count and size of OpenCV's FFmpeg reader, byte for byte") {
  struct Case {
    std::string name, input, output;
    int frames;
  };
  const std::vector<Case> cases = {
      // Odd sizes: the coded picture (322 x 256) is larger than the visible one.
      {"h264.mp4", kPattern, "-c:v libx264 -pix_fmt yuv420p", 50},
      // Tagged BT.709, limited range: OpenCV 4.6 converts with swscale's default matrix.
      {"h264_bt709.mp4", kPattern,
       "-c:v libx264 -pix_fmt yuv420p -colorspace bt709 -color_primaries bt709 -color_trc bt709", 50},
      // Full range, 4:2:2: not the special-cased 4:2:0 converter.
      {"mjpeg.avi", kPattern, "-c:v mjpeg -pix_fmt yuvj422p -q:v 3", 50},
      // 10 bits, 4:4:4.
      {"h264_444p10.mkv", kPattern, "-c:v libx264 -pix_fmt yuv444p10le", 50},
      // An audio stream whose packets come between the video's.
      {"with_audio.mp4", kPattern + " -f lavfi -i sine=frequency=440:duration=2", "-c:v libx264 -c:a aac -shortest",
       50},
      {"vp9.webm", kPattern, "-c:v libvpx-vp9 -b:v 200k", 50},
      // A frame rate that is not a whole number.
      {"ntsc.mp4", "-f lavfi -i testsrc2=size=160x120:rate=30000/1001 -frames:v 20", "-c:v libx264", 20},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const std::string path = Encode(c.name, c.input, c.output);
    const Compared all = CompareWithOpenCv(path);
    CHECK(all.frames == c.frames);
    CHECK(all.identical == all.frames);
    // Frames passed over with Grab leave the next ones as they were.
    const Compared grabbing = CompareWithOpenCv(path, 3);
    CHECK(grabbing.identical == grabbing.frames);
  }
}

TEST_CASE("small frames are decoded on one thread, large ones on several: the same frames either way") {
  const std::string small = Encode("small.mp4", kPattern, "-c:v libx264");
  CHECK(FfmpegReader::Open(small)->threads() == 1);
  const std::string large =
      Encode("large.mp4", "-f lavfi -i testsrc2=size=1280x720:rate=25:duration=1", "-c:v libx264 -preset veryfast");
  CHECK(FfmpegReader::Open(large)->threads() == std::min(16, cv::getNumberOfCPUs()));
  for (const int threads : {0, 1, 3}) {
    CAPTURE(threads);
    if (threads > 0) CHECK(FfmpegReader::Open(large, threads)->threads() == threads);
    const Compared all = CompareWithOpenCv(large, 0, 1 << 30, threads);
    CHECK(all.frames == 25);
    CHECK(all.identical == 25);
  }
}

TEST_CASE("a video whose display matrix turns it is turned as OpenCV turns it") {
  const std::string plain = Encode("upright.mp4", kPattern, "-c:v libx264");
  for (const int degrees : {90, 180, 270}) {
    CAPTURE(degrees);
    const std::string turned =
        Encode("turned_" + std::to_string(degrees) + ".mp4", "-i " + Quote(plain), "-c copy -metadata:s:v:0 rotate=" + std::to_string(degrees));
    auto reader = FfmpegReader::Open(turned);
    REQUIRE(reader);
    CHECK(reader->rotation() == degrees);
    const Compared all = CompareWithOpenCv(turned);
    CHECK(all.frames == 50);
    CHECK(all.identical == 50);
  }
}

TEST_CASE("what FFmpeg cannot open as a video gives no reader") {
  const std::string dir = hemiface::testing::FreshDir("ffmpeg_reader_bad");
  CHECK_FALSE(FfmpegReader::Open(dir + "/missing.mp4"));
  Shell("printf 'not a video at all' > " + Quote(dir + "/text.mp4"));
  CHECK_FALSE(FfmpegReader::Open(dir + "/text.mp4"));
  // Sound only: no video stream.
  const std::string audio = dir + "/sound.m4a";
  Shell("ffmpeg -nostdin -y -loglevel error -f lavfi -i sine=duration=1 -c:a aac " + Quote(audio));
  CHECK_FALSE(FfmpegReader::Open(audio));
}

// All frames of the nine videos matched on 2026-12-17; the test takes the first 300 of each.
constexpr int kSharedFrames = 300;

TEST_CASE("the shared real videos: the first 300 frames as OpenCV's reader gives them") {
  const std::string videos = hemiface::testing::SharedDataOrSkip("videos");
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(videos)) {
    if (!entry.is_regular_file()) continue;
    CAPTURE(entry.path().string());
    const Compared first = CompareWithOpenCv(entry.path().string(), 0, kSharedFrames);
    CHECK(first.frames > 0);
    CHECK(first.identical == first.frames);
    ++checked;
  }
  CHECK(checked > 0);
}
