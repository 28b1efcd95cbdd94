#pragma once
// A video file decoded by FFmpeg's libraries (libavformat, libavcodec, libswscale), with the
// frames and properties OpenCV 4.6's FFmpeg reader (cv::VideoCapture with cv::CAP_FFMPEG)
// gives: the first video stream, its frames converted to BGR by the same swscale call, turned
// as the file's display matrix says, the same frame rate and frame count. What differs: the
// number of decoding threads (see Open). OpenCV decodes on as many threads as there are cpus
// and has no setting for it in 4.6; on small videos that costs half as much CPU again as one
// thread (bench/reader_bench.cc, docs/speed.md), while the pipeline already decodes on a
// thread of its own beside the tracker (CreatePrefetchingSource).
// tests/framework/ffmpeg_reader_test checks the frames against OpenCV's, byte for byte.
//
// Not thread safe: one thread reads a reader at a time.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace hemiface {

class FfmpegReader {
 public:
  // Frames up to this size (640 x 480) are decoded on one thread by default: a thread
  // decodes them faster than the dlib tracker tracks them. Larger ones on as many threads as
  // OpenCV uses, so that decoding does not set the pace (1080p takes about 8 ms a frame on
  // one thread of the machine in docs/speed.md).
  static constexpr int kOneThreadMaxPixels = 640 * 480;

  // Opens the first video stream of `path` and its decoder, on `threads` threads (0: one up
  // to kOneThreadMaxPixels, else one per cpu, at most 16, as OpenCV). Returns null when
  // FFmpeg cannot open the file, finds no video stream or no decoder for it.
  static std::unique_ptr<FfmpegReader> Open(const std::string& path, int threads = 0);

  FfmpegReader(const FfmpegReader&) = delete;
  FfmpegReader& operator=(const FfmpegReader&) = delete;
  ~FfmpegReader();

  // Decodes the next frame into *bgr (a new buffer, CV_8UC3, turned by rotation()); false at
  // the end of the video or at a frame that cannot be decoded or converted.
  bool Read(cv::Mat* bgr);
  // Decodes the next frame without converting it; false as Read.
  bool Grab();

  // As OpenCV 4.6's CAP_PROP_FPS: the stream's average frame rate, else 1 / the time base.
  double fps() const;
  // As CAP_PROP_FRAME_COUNT: the container's count, else duration × fps rounded; may be 0.
  int64_t frame_count() const;
  // The frames' size, after the rotation (as CAP_PROP_FRAME_WIDTH / _HEIGHT).
  int width() const;
  int height() const;
  // The display matrix's rotation, degrees counterclockwise (0, 90, 180 or 270); as OpenCV 4.6
  // does, the frames are turned clockwise by it.
  int rotation() const;
  // The decoder's thread count.
  int threads() const;

 private:
  struct Impl;
  explicit FfmpegReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hemiface
