// hemiface_reader_bench VIDEO [--rounds N]
//
// What decoding a video costs with OpenCV's FFmpeg reader (cv::VideoCapture, cv::CAP_FFMPEG:
// as many decoding threads as cpus) and with hemiface's (framework/io/ffmpeg_reader.h: one
// thread up to 640 x 480, the count it prints), in one process, the two alternating N times (default 3): wall time and the
// process's CPU time (user + system, every thread) per round, their medians, and whether the
// two gave the same frames, byte for byte. Asserts nothing.

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <opencv2/core/version.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "bench/machine.h"
#include "framework/io/ffmpeg_reader.h"
#include "framework/stats/descriptive.h"

namespace hemiface::bench {
namespace {

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

struct Round {
  double wall_s = 0, cpu_s = 0;
  int64_t frames = 0;
};

// Times one full read of the video; `read` fills the next frame and returns false at the end.
template <typename Read>
Round TimeRead(Read read) {
  Round round;
  const double cpu = CpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  cv::Mat image;
  while (read(&image)) ++round.frames;
  round.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  round.cpu_s = CpuSeconds() - cpu;
  return round;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return Percentile(v, 0.5);
}

int Run(int argc, char** argv) {
  std::string video;
  int rounds = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rounds" && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else if (video.empty() && a.rfind("--", 0) != 0) {
      video = a;
    } else {
      std::cerr << "usage: hemiface_reader_bench VIDEO [--rounds N]\n";
      return 2;
    }
  }
  if (video.empty()) {
    std::cerr << "usage: hemiface_reader_bench VIDEO [--rounds N]\n";
    return 2;
  }
  std::cout << "reader benchmark: " << video << ", " << CpuModel() << ", " << UsableCpus() << " cpus, OpenCV "
            << CV_VERSION << "\n";
  std::vector<double> opencv_wall, opencv_cpu, ours_wall, ours_cpu;
  int64_t frames = 0;
  for (int r = 0; r < rounds; ++r) {
    cv::VideoCapture capture(video, cv::CAP_FFMPEG);
    if (!capture.isOpened()) {
      std::cerr << "hemiface_reader_bench: OpenCV cannot open '" << video << "'\n";
      return 3;
    }
    const Round theirs = TimeRead([&](cv::Mat* m) { return capture.read(*m) && !m->empty(); });
    auto reader = FfmpegReader::Open(video);
    if (!reader) {
      std::cerr << "hemiface_reader_bench: FfmpegReader cannot open '" << video << "'\n";
      return 3;
    }
    const Round ours = TimeRead([&](cv::Mat* m) { return reader->Read(m); });
    std::cout << "round " << r + 1 << ": OpenCV " << Fixed(theirs.wall_s, 3) << " s wall, " << Fixed(theirs.cpu_s, 3)
              << " s CPU (" << theirs.frames << " frames); FfmpegReader " << Fixed(ours.wall_s, 3) << " s wall, "
              << Fixed(ours.cpu_s, 3) << " s CPU (" << ours.frames << " frames, " << reader->threads() << " thread(s))\n";
    opencv_wall.push_back(theirs.wall_s);
    opencv_cpu.push_back(theirs.cpu_s);
    ours_wall.push_back(ours.wall_s);
    ours_cpu.push_back(ours.cpu_s);
    frames = ours.frames;
  }
  // The frames compared in a last, untimed pass over both readers side by side.
  int64_t compared = 0, differing = 0, only_one = 0;
  {
    cv::VideoCapture capture(video, cv::CAP_FFMPEG);
    auto reader = FfmpegReader::Open(video);
    cv::Mat theirs, ours;
    while (true) {
      const bool a = capture.read(theirs) && !theirs.empty(), b = reader->Read(&ours);
      if (a != b) ++only_one;
      if (!a || !b) break;
      ++compared;
      if (theirs.size() != ours.size() || cv::norm(theirs, ours, cv::NORM_INF) != 0) ++differing;
    }
  }
  std::cout << "median: OpenCV " << Fixed(Median(opencv_wall), 3) << " s wall, " << Fixed(Median(opencv_cpu), 3)
            << " s CPU; FfmpegReader " << Fixed(Median(ours_wall), 3) << " s wall, " << Fixed(Median(ours_cpu), 3)
            << " s CPU\n";
  std::cout << "CPU per frame: OpenCV " << Fixed(1000 * Median(opencv_cpu) / std::max<int64_t>(1, frames), 3)
            << " ms, FfmpegReader " << Fixed(1000 * Median(ours_cpu) / std::max<int64_t>(1, frames), 3)
            << " ms; FfmpegReader / OpenCV CPU: " << Fixed(Median(ours_cpu) / Median(opencv_cpu), 2) << "\n";
  std::cout << "frames compared: " << compared << ", " << differing << " differing"
            << (only_one ? "; one reader gave a frame more" : "") << "\n";
  return 0;
}

}  // namespace
}  // namespace hemiface::bench

int main(int argc, char** argv) { return hemiface::bench::Run(argc, argv); }
