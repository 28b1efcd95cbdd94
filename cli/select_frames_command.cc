// `hemiface select-frames VIDEO --count N --out DIR [--rule appearance|even] [--annotate TRACKER
// [--landmarks FILE]]`: keyframes for a person-specific model, by the MSc report's rule or
// evenly spaced, optionally annotated by a tracker (so a model can be trained without hand
// annotation) or from a landmark file (corrected landmarks, a phantom's ground truth).

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "backends/builtin_trackers.h"
#include "cli/commands.h"
#include "cli/json_file.h"
#include "cli/option_parsing.h"
#include "framework/io/opencv_io.h"
#include "framework/io/pts_io.h"
#include "framework/io/video_source.h"
#include "framework/training/keyframes.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"
#include "framework/util/time_format.h"
#include "framework/util/version.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

struct Settings {
  std::string video, out, annotate, landmarks, rule = "appearance";
  int count = 20;
  bool overwrite = false;
};

std::string FrameName(int64_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%06lld", static_cast<long long>(index));
  return name;
}

}  // namespace

int RunSelectFrames(const std::vector<std::string>& args) {
  Settings s;
  po::options_description options("Options");
  options.add_options()
      ("help,h", "show this help")
      ("video", po::value(&s.video), "the video to pick frames from")
      ("count,n", po::value(&s.count)->default_value(s.count), "about how many frames to keep")
      ("rule", po::value(&s.rule)->default_value(s.rule), "appearance (the report's thumbnail rule) or even (COUNT frames evenly spaced)")
      ("annotate", po::value(&s.annotate), "write a .pts file beside each frame from this tracker (e.g. dlib)")
      ("landmarks", po::value(&s.landmarks), "with --annotate replay: the landmark file (frames.csv, OpenFace CSV or .pts folder)")
      ("out,o", po::value(&s.out), "output folder (required): frame_NNNNNN.png (+ .pts), selection.json")
      ("overwrite", po::bool_switch(&s.overwrite), "replace a selection already in the output folder");
  po::positional_options_description positional;
  positional.add("video", 1);
  po::variables_map vm;
  ParseStrict("select-frames", args, options, positional, &vm);
  if (vm.count("help")) {
    std::cout << "usage: hemiface select-frames VIDEO --count N --out DIR [--rule appearance|even] [--annotate dlib]\n\n"
                 "Keeps frame 0 and every frame whose 64-px grey thumbnail differs from the last kept frame's by\n"
                 "more than a tolerance (mean absolute grey level); the tolerance is searched so that about N\n"
                 "frames are kept. With --rule even, N frames evenly spaced (first and last included): for videos\n"
                 "where head motion, not expression, changes the thumbnails most. Frames are written as PNG; with\n"
                 "--annotate, the tracker's landmarks of each frame (detected afresh) as a .pts file beside it\n"
                 "(300-W convention, 1-based); --annotate replay --landmarks FILE copies a landmark file's rows.\n"
              << options << "\n";
    return 0;
  }
  if (s.video.empty()) throw Error(ErrorKind::kUsage, "missing VIDEO (see 'hemiface select-frames --help')");
  if (s.out.empty()) throw Error(ErrorKind::kUsage, "missing --out DIR (see 'hemiface select-frames --help')");
  if (s.count < 1) throw Error(ErrorKind::kUsage, "--count must be >= 1, got " + std::to_string(s.count));
  if (s.rule != "appearance" && s.rule != "even")
    throw Error(ErrorKind::kUsage, "--rule must be appearance or even, got '" + s.rule + "'");
  if (!s.landmarks.empty() && s.annotate != "replay") throw Error(ErrorKind::kUsage, "--landmarks needs --annotate replay");
  if (s.annotate == "replay" && s.landmarks.empty()) throw Error(ErrorKind::kUsage, "--annotate replay needs --landmarks FILE");
  std::unique_ptr<Tracker> tracker;
  if (!s.annotate.empty()) {
    TrackerRegistry trackers("tracker");
    RegisterBuiltinTrackers(&trackers);
    TrackerConfig config;
    config.replay.landmarks_path = s.landmarks;
    tracker = trackers.Get(s.annotate).create(config);
  }

  // Pass 1: thumbnails of every frame (64 px wide grey: ~3 KB a frame).
  std::vector<cv::Mat> thumbnails;
  {
    std::unique_ptr<VideoSource> source = CreatePrefetchingSource(OpenVideoSource(s.video, VideoSourceOptions()));
    Frame frame;
    while (source->Next(&frame)) thumbnails.push_back(KeyframeThumbnail(frame.image));
  }
  if (thumbnails.empty()) throw Error(ErrorKind::kInput, "video '" + s.video + "' has no frames");
  KeyframeSelection selection;
  if (s.rule == "even") {
    selection.frames = EvenlySpacedFrames(static_cast<int64_t>(thumbnails.size()), s.count);
  } else {
    selection = SelectAboutKeyframes(thumbnails, s.count);
  }

  std::error_code ec;
  fs::create_directories(s.out, ec);
  if (ec || !fs::is_directory(s.out)) throw Error(ErrorKind::kOutput, "cannot create output folder '" + s.out + "'");
  const std::string summary_path = (fs::path(s.out) / "selection.json").string();
  if (!s.overwrite && fs::exists(summary_path))
    throw Error(ErrorKind::kOutput, "output folder '" + s.out + "' already holds a selection; pass --overwrite to replace it");

  // Pass 2: write the kept frames (and their landmarks).
  nlohmann::json frames = nlohmann::json::array();
  int64_t annotated = 0;
  {
    std::unique_ptr<VideoSource> source = OpenVideoSource(s.video, VideoSourceOptions());
    Frame frame;
    size_t next = 0;
    while (next < selection.frames.size() && source->Next(&frame)) {
      if (frame.index != selection.frames[next]) continue;
      ++next;
      const std::string stem = (fs::path(s.out) / FrameName(frame.index)).string();
      if (!WriteImageFile(stem + ".png", frame.image)) throw Error(ErrorKind::kOutput, "cannot write '" + stem + ".png'");
      nlohmann::json entry = {{"frame", frame.index}, {"timestamp", frame.timestamp_s}, {"image", FrameName(frame.index) + ".png"}};
      if (tracker) {
        frame.starts_sequence = true;  // each keyframe detected afresh
        const TrackResult track = tracker->Track(frame);
        if (track.success) {
          WritePts(stem + ".pts", track.landmarks.points);
          entry["landmarks"] = FrameName(frame.index) + ".pts";
          ++annotated;
        } else {
          entry["landmarks"] = nullptr;
          entry["annotation_failed"] = track.message;
        }
      }
      frames.push_back(entry);
    }
  }
  nlohmann::json summary = {{"hemiface_version", kVersion},
                            {"command", "select-frames"},
                            {"created", NowIso8601()},
                            {"video", {{"path", s.video}, {"sha256", Sha256OfFile(s.video)}, {"frames", thumbnails.size()}}},
                            {"rule", s.rule == "even" ? "even: count frames evenly spaced, the first and the last included"
                                                      : "appearance: keep frame 0 and each frame whose 64-px grey thumbnail "
                                                        "differs from the last kept one's by more than the tolerance (mean "
                                                        "absolute grey level)"},
                            {"count_requested", s.count},
                            {"tolerance", s.rule == "even" ? nlohmann::json(nullptr) : nlohmann::json(selection.tolerance)},
                            {"frames", frames}};
  if (tracker) summary["annotation"] = {{"tracker", s.annotate}, {"settings", tracker->Describe()}, {"annotated", annotated}};
  WriteJsonFile(summary, summary_path);
  std::cout << "kept " << selection.frames.size() << " of " << thumbnails.size() << " frames";
  if (s.rule == "even") {
    std::cout << " (evenly spaced)";
  } else {
    std::cout << " (tolerance " << selection.tolerance << " grey levels)";
  }
  if (tracker) std::cout << ", " << annotated << " annotated by " << s.annotate;
  std::cout << "\nframes: " << s.out << "\nsummary: " << summary_path << "\n";
  return 0;
}

}  // namespace hemiface::cli
