// hemiface_throughput_bench VIDEO [--frames N]
//
// Frames per second of three ways through the same video, in one process, one after another:
//   1. decode only: a plain cv::VideoCapture read loop, the floor no tracker can beat;
//   2. hemiface: the pipeline exactly as `hemiface measure --tracker dlib --measure procrustes`
//      runs it, writing frames.csv and statistics into a temporary folder;
//   3. the naive dlib loop: full-frame HOG detection and the shape predictor on every frame.
// Decode only and hemiface run again at the end and the means of both runs are compared, since a
// shared machine drifts. Prints one fact per line, to paste into a README; asserts nothing
// about the numbers.

#include <sys/resource.h>
#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <opencv2/core/version.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "backends/aam/aam_tracker.h"
#include "backends/asm/asm_tracker.h"
#include "backends/dlib/dlib_tracker.h"
#include "bench/machine.h"
#include "bench/naive_dlib_loop.h"
#include "framework/io/video_source.h"
#include "framework/pipeline/frames_csv_writer.h"
#include "framework/pipeline/pipeline.h"
#include "framework/pipeline/statistics_sink.h"
#include "framework/pose/head_pose_stage.h"
#include "framework/util/errors.h"
#include "framework/util/time_format.h"
#include "measures/builtin_measures.h"

namespace hemiface::bench {
namespace fs = std::filesystem;
namespace {

constexpr const char* kUsage = "usage: hemiface_throughput_bench VIDEO [--frames N] [--aam-model MODEL] [--asm-model MODEL]";
// hemiface's speed goal relative to decoding alone: the acceptance bar and the issue's aim.
constexpr double kTargetRatio = 0.3;
constexpr double kIssueGoalRatio = 0.5;

struct Arguments {
  std::string video;
  int64_t max_frames = std::numeric_limits<int64_t>::max();
  std::string aam_model;  // also time the AAM tracker (project-out) with this model
  std::string asm_model;  // also time the ASM tracker with this model
  bool help = false;
};

Arguments ParseArguments(int argc, char** argv) {
  Arguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      args.help = true;
      return args;
    }
    if (arg == "--aam-model" || arg == "--asm-model") {
      if (i + 1 == argc) throw Error(ErrorKind::kUsage, arg + " needs a value; " + std::string(kUsage));
      (arg == "--aam-model" ? args.aam_model : args.asm_model) = argv[++i];
      continue;
    }
    if (arg == "--frames") {
      if (i + 1 == argc) throw Error(ErrorKind::kUsage, "--frames needs a value; " + std::string(kUsage));
      const std::string value = argv[++i];
      size_t used = 0;
      long long n = 0;
      try {
        n = std::stoll(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size() || n < 1)
        throw Error(ErrorKind::kUsage, "--frames: expected a positive integer, got '" + value + "'");
      args.max_frames = n;
    } else if (!arg.empty() && arg[0] == '-') {
      throw Error(ErrorKind::kUsage, "unknown option '" + arg + "'; " + kUsage);
    } else if (args.video.empty()) {
      args.video = arg;
    } else {
      throw Error(ErrorKind::kUsage, "more than one video given; " + std::string(kUsage));
    }
  }
  if (args.video.empty()) throw Error(ErrorKind::kUsage, std::string("missing VIDEO; ") + kUsage);
  return args;
}

// Ends a source after `max_frames` frames, so --frames bounds the pipeline as it bounds the
// other loops.
class FrameLimitedSource final : public VideoSource {
 public:
  FrameLimitedSource(std::unique_ptr<VideoSource> source, int64_t max_frames)
      : source_(std::move(source)), info_(source_->info()), remaining_(max_frames) {
    if (info_.expected_frames > max_frames) info_.expected_frames = max_frames;
  }

  bool Next(Frame* frame) override {
    if (remaining_ == 0) return false;
    --remaining_;
    return source_->Next(frame);
  }

  const VideoInfo& info() const override { return info_; }

 private:
  std::unique_ptr<VideoSource> source_;
  VideoInfo info_;
  int64_t remaining_;
};

struct Throughput {
  int64_t frames = 0;
  double wall_s = 0;
  double fps() const { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0; }
};

Throughput DecodeOnly(const std::string& path, int64_t max_frames) {
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  if (!capture.isOpened()) throw Error(ErrorKind::kInput, "cannot decode '" + path + "' as a video");
  Throughput result;
  cv::Mat image;
  const auto start = std::chrono::steady_clock::now();
  while (result.frames < max_frames && capture.read(image) && !image.empty()) ++result.frames;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// A fresh folder under the system's temporary directory, removed when this goes out of scope.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string pattern = (fs::temp_directory_path() / "hemiface_bench_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
      throw Error(ErrorKind::kOutput, "cannot create a temporary folder in '" + fs::temp_directory_path().string() + "'");
    path_ = pattern;
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  ~TemporaryFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }

  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The pipeline of `hemiface measure --tracker dlib --measure procrustes` with its pose step
// (frontal procrustes, the pose columns), minus what it does before and after the frames
// (summary.json, and the pose step's identity from the first 3 s: no per-frame work).
// With `pose_step` false: `--pose-correction none`.
PipelineStats RunHemiface(std::unique_ptr<VideoSource> source, Tracker& tracker, bool pose_step = true) {
  MeasureRegistry measures("measure");
  RegisterBuiltinMeasures(&measures);
  MeasureConfig measure_config;
  measure_config.scheme = tracker.scheme();
  measure_config.procrustes.pose_corrected = pose_step;
  const std::unique_ptr<Measure> procrustes = measures.Get("procrustes").create(measure_config);
  const std::unique_ptr<Measure> pose_columns = CreatePoseColumns(false, tracker.scheme().num_points);
  HeadPoseStage pose(BuiltinFaceModel3d(), HeadPoseStageOptions(), source->info().width, source->info().height);
  std::vector<std::vector<std::string>> columns = {procrustes->ColumnNames()};
  std::vector<Measure*> lane = {procrustes.get()};
  if (pose_step) {
    columns.insert(columns.begin(), pose_columns->ColumnNames());
    lane.insert(lane.begin(), pose_columns.get());
  }

  const TemporaryFolder out;
  FramesCsvWriter csv((out.path() / "frames.csv").string(), tracker.scheme().num_points, columns);
  StatisticsSink statistics(columns);
  const PipelineStats stats = RunPipeline(*source, tracker, lane, {&csv, &statistics}, {}, pose_step ? &pose : nullptr);
  csv.Close();
  return stats;
}

std::string TargetVerdict(double hemiface_over_decode) {
  if (hemiface_over_decode >= kIssueGoalRatio) return "target and issue goal met";
  if (hemiface_over_decode >= kTargetRatio) return "target met, issue goal not";
  return "target not met";
}

int Run(const Arguments& args) {
  if (args.help) {
    std::cout << kUsage << "\n";
    return 0;
  }
  // Opening everything before the first timed loop makes a bad video or model fail at once.
  std::unique_ptr<VideoSource> video = OpenVideoSource(args.video, VideoSourceOptions{});
  const VideoInfo info = video->info();
  // Decoding runs ahead in its own thread, as in `hemiface measure`.
  auto open_source = [&](std::unique_ptr<VideoSource> opened) {
    return CreatePrefetchingSource(std::make_unique<FrameLimitedSource>(std::move(opened), args.max_frames));
  };
  std::unique_ptr<VideoSource> source = open_source(std::move(video));
  const DlibTrackerOptions tracker_options;
  const std::unique_ptr<Tracker> tracker = CreateDlibTracker(tracker_options);

  std::cout << "hemiface throughput benchmark\n"
            << "date: " << NowIso8601() << "\n"
            << "cpu: " << CpuModel() << "\n"
            << "nproc: " << UsableCpus() << "\n"
#ifdef NDEBUG
            << "build: optimised (NDEBUG)\n"
#else
            << "build: NOT optimised (NDEBUG unset): dlib runs several times slower, numbers are not representative\n"
#endif
            << "opencv: " << CV_VERSION << "\n"
            << "video: " << args.video << "\n"
            << "resolution: " << info.width << "x" << info.height << "\n"
            << "container frames: " << info.expected_frames << "\n"
            << "frame limit: " << (args.max_frames == std::numeric_limits<int64_t>::max() ? "none" : std::to_string(args.max_frames))
            << "\n"
            << std::flush;

  const Throughput decode_first = DecodeOnly(args.video, args.max_frames);
  std::cout << "decode-only run 1: " << decode_first.frames << " frames, " << Fixed(decode_first.fps(), 1) << " fps\n"
            << std::flush;

  const PipelineStats hemiface_first = RunHemiface(std::move(source), *tracker);
  std::cout << "hemiface run 1 (dlib tracker defaults, pose step, procrustes, frames.csv and statistics): " << hemiface_first.frames
            << " frames, " << hemiface_first.frames_success << " tracked, " << Fixed(hemiface_first.fps, 1) << " fps\n";
  const PipelineStats no_pose =
      RunHemiface(open_source(OpenVideoSource(args.video, VideoSourceOptions{})), *tracker, /*pose_step=*/false);
  std::cout << "hemiface without the pose step (--pose-correction none): " << no_pose.frames << " frames, "
            << Fixed(no_pose.fps, 1) << " fps; the pose step adds "
            << Fixed(1000.0 * (1.0 / hemiface_first.fps - 1.0 / no_pose.fps), 3) << " ms per frame\n";
  // Before the naive loop loads its own copy of the model: the process peak so far.
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::cout << "peak RSS after the hemiface phase: " << Fixed(static_cast<double>(usage.ru_maxrss) / 1024.0, 1) << " MiB\n"
            << std::flush;

  const NaiveLoopResult naive = RunNaiveDlibLoop(args.video, tracker_options.model_path, args.max_frames);
  const double naive_fps = naive.fps();
  std::cout << "naive dlib loop (full-frame detection + shape predictor every frame): " << naive.frames << " frames, "
            << naive.frames_with_face << " with a face, " << Fixed(naive_fps, 1) << " fps\n"
            << std::flush;

  const Throughput decode_second = DecodeOnly(args.video, args.max_frames);
  std::cout << "decode-only run 2: " << decode_second.frames << " frames, " << Fixed(decode_second.fps(), 1) << " fps\n"
            << std::flush;
  const PipelineStats hemiface_second = RunHemiface(open_source(OpenVideoSource(args.video, VideoSourceOptions{})), *tracker);
  const double decode_fps = 0.5 * (decode_first.fps() + decode_second.fps());
  const double hemiface_fps = 0.5 * (hemiface_first.fps + hemiface_second.fps);
  const double hemiface_ratio = hemiface_fps / decode_fps;
  std::cout << "hemiface run 2: " << hemiface_second.frames << " frames, " << hemiface_second.frames_success << " tracked, "
            << Fixed(hemiface_second.fps, 1) << " fps\n"
            << "decode-only mean: " << Fixed(decode_fps, 1) << " fps\n"
            << "hemiface mean: " << Fixed(hemiface_fps, 1) << " fps\n"
            << "hemiface / decode-only: " << Fixed(hemiface_ratio, 3) << "x\n"
            << "naive / decode-only: " << Fixed(naive_fps / decode_fps, 3) << "x\n"
            << "hemiface / naive: " << Fixed(hemiface_fps / naive_fps, 2) << "x\n"
            << "target: hemiface >= " << Fixed(kTargetRatio, 1) << "x decode-only (issue goal " << Fixed(kIssueGoalRatio, 1)
            << "x): " << TargetVerdict(hemiface_ratio) << "\n";
  // The user-trained trackers, each timed like the dlib run.
  auto time_model_tracker = [&](const std::string& name, const std::string& model, const std::unique_ptr<Tracker>& t) {
    const PipelineStats run = RunHemiface(open_source(OpenVideoSource(args.video, VideoSourceOptions{})), *t);
    std::cout << "hemiface " << name << " run (" << model << "): " << run.frames << " frames, " << run.frames_success
              << " tracked, " << Fixed(run.fps, 1) << " fps\n"
              << name << " / decode-only: " << Fixed(run.fps / decode_fps, 3) << "x\n"
              << name << " / hemiface dlib: " << Fixed(run.fps / hemiface_fps, 2) << "x\n";
  };
  if (!args.aam_model.empty()) {
    AamTrackerOptions options;
    options.model_path = args.aam_model;
    time_model_tracker("aam", "project-out, " + args.aam_model, CreateAamTracker(options));
  }
  if (!args.asm_model.empty()) {
    AsmTrackerOptions options;
    options.model_path = args.asm_model;
    time_model_tracker("asm", args.asm_model, CreateAsmTracker(options));
  }
  return 0;
}

}  // namespace
}  // namespace hemiface::bench

int main(int argc, char** argv) {
  try {
    return hemiface::bench::Run(hemiface::bench::ParseArguments(argc, argv));
  } catch (const hemiface::Error& e) {
    std::cerr << "hemiface_throughput_bench: " << e.what() << "\n";
    return hemiface::ExitCode(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "hemiface_throughput_bench: internal error: " << e.what() << "\n";
    return 1;
  }
}
