#pragma once
// What `measure` and `compare` share: the tracker and measure options, and one tracker's
// run of the measures over an input into a folder (frames.csv, summary.json).

#include <atomic>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "backends/builtin_trackers.h"
#include "cli/option_parsing.h"
#include "cli/pose_options.h"
#include "framework/frames_csv.h"
#include "framework/pipeline.h"
#include "framework/statistics.h"
#include "framework/video_source.h"
#include "measures/builtin_measures.h"

namespace hemiface::cli {

struct MeasureSettings {
  std::string input, out, tracker, model;
  std::vector<std::string> measures;
  bool stills = false, overwrite = false, quiet = false;
  double folder_fps = 25;
  TrackerConfig tracker_config;
  std::vector<std::string> procrustes_regions, procrustes_points, procrustes_weights;
  bool procrustes_no_midline = false;
  int texture_pixels_per_iod = TextureReflectionOptions().pixels_per_iod;
  bool texture_no_equalise = false;
  double texture_max_angle_deg = TextureReflectionOptions().max_surface_angle_deg;
  int neutral_frame = -1;
  double neutral_time = -1;
  std::string neutral_landmarks;
  double neutral_window = 3.0;
  bool movement_scale = false, movement_no_midline = false;
  PoseSettings pose;
};

// measure's own options: --help, INPUT, --out, --tracker, --resume, --no-report, --overlay
// (cli/measure_command.cc; batch offers them, but INPUT, --out, --resume and --overlay, as
// manifest columns).
struct MeasureCommandSettings {
  bool no_report = false, resume = false;
  double checkpoint_interval_s = 5;
  std::string overlay_path;
};
po::options_description MeasureCommandOptions(MeasureSettings* s, MeasureCommandSettings* c);

// The options of measure and compare about the run: --measure, --stills, --fps,
// --overwrite, --quiet.
po::options_description RunOptions(MeasureSettings* s);

// Parses a run command's args: its own `general` options, RunOptions,
// TrackerAndMeasureOptions and PoseOptions (checked); INPUT positional. Returns all the options (for --help and
// summary.json).
po::options_description ParseRunCommand(const std::string& command, const po::options_description& general,
                                        MeasureSettings* s, bool model_option, const std::vector<std::string>& args,
                                        po::variables_map* vm);

// The option groups of the trackers and the measures. `model_option`: whether the single
// --model of measure is offered (compare has one per tracker instead).
po::options_description TrackerAndMeasureOptions(MeasureSettings* s, bool model_option);

// The measures to run: s.measures split, "all" expanded, duplicates dropped, procrustes by
// default; each checked against the registry (Error(kUsage) naming the known ones).
std::vector<std::string> ResolveMeasureNames(const MeasureSettings& s, const MeasureRegistry& measures);

// Tracker options given for none of `trackers`, measure options for none of `measures`,
// and conflicting neutral choices: Error(kUsage).
void CheckOptionConflicts(const po::variables_map& vm, const std::vector<std::string>& trackers,
                          const std::vector<std::string>& measures);

// The face detection options are parsed once (into the dlib options); every other tracker
// that detects gets the same. --model, if given, goes to dlib, aam and asm.
void ShareDetectionOptions(MeasureSettings* s);

// Progress on stderr: one updating line on a terminal, a line every 5 s otherwise.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool enabled);
  void operator()(const PipelineProgress& p);
  void Finish();

 private:
  bool enabled_, tty_;
  bool printed_ = false;
  double last_line_s_ = -1e9;
};

// One tracker measuring an input into a folder: its tracker (from the registry), the pose
// step (its identity fitted on the first frames, tracked with this tracker), the measures
// (the movement measure's neutral face resolved with this tracker), frames.csv and
// summary.json ("running" until Finish). The constructor validates everything (models
// loaded, options checked) without touching the folder; Start creates it and its files.
class MeasureRun {
 public:
  using SourceFactory = std::function<std::unique_ptr<VideoSource>()>;
  MeasureRun(const MeasureSettings& s, const std::string& tracker_name, const std::vector<std::string>& measure_names,
             const std::string& out, const TrackerRegistry& trackers, const MeasureRegistry& measures,
             const SourceFactory& open_source, const VideoInfo& info, const std::string& command,
             const nlohmann::json& options);
  ~MeasureRun();

  // Error(kOutput) if the folder already holds results and `overwrite` was not given.
  void CheckOutput() const;
  // Creates the folder, summary.json ("running") and frames.csv. requires: CheckOutput passed.
  void Start();

  // Instead of Start (--resume): continues the interrupted or killed run in the folder. Its
  // summary.json must be of the same input (SHA-256) and the same tracker and measure
  // options (Error(kUsage) naming what differs, or saying there is nothing to resume).
  // With the run's checkpoint (cli/run_checkpoint.h), frames.csv is cut back to the frames
  // it covers and the tracker and the pose step go on from its state: the resumed run gives
  // what the uninterrupted one would have (exact()). Without a usable one, a last row cut
  // short is dropped and the pose step refits the frames done from their landmarks. Either
  // way the rows kept go into the statistics, and frames.csv is opened to append. Returns
  // the number of frames already done (to skip).
  int64_t Resume();
  // After Resume: whether it went on from a checkpoint; if not, why not.
  bool exact() const { return exact_; }
  const std::string& inexact_why() const { return inexact_why_; }
  // For a resumed run: `source` without the frames already done. Without a checkpoint the
  // tracker first sees the last kResumeWarmUpFrames of them (their results are dropped), so
  // that it arrives at the first new frame tracking, as the interrupted run did, not
  // detecting afresh (close to that run's landmarks, not the same).
  std::unique_ptr<VideoSource> SkipDone(std::unique_ptr<VideoSource> source);
  static constexpr int64_t kResumeWarmUpFrames = 50;

  // For the pipeline's checkpoint callback (PipelineCallbacks::checkpoint): writes
  // checkpoint.bin for the frames so far (this pass's: `so_far`), with the tracker's state
  // after the last of them. Throws Error(kOutput) when it cannot.
  void Checkpoint(const std::string& tracker_state, const PipelineStats& so_far);

  // The tracker, measures and sinks for the pipeline. requires: Start or Resume.
  PipelineLane Lane();
  const Tracker& tracker() const { return *tracker_; }
  const std::string& out() const { return out_; }
  // The movement measure's neutral face (its "neutral" description), or null.
  nlohmann::json NeutralOrigin() const;

  // The run failed with `error` (a write error): summary.json says "failed" if it can be
  // written.
  void Fail(const std::string& error);

  // Closes frames.csv, completes summary.json with the run's numbers and returns it:
  // status "complete", "interrupted", or "truncated" when the input ended well before the
  // frame count its container announces.
  nlohmann::json Finish(const PipelineStats& stats);

 private:
  std::string out_, csv_path_, summary_path_;
  bool overwrite_ = false;
  bool stills_ = false;  // --stills: every frame starts a sequence
  std::vector<std::vector<std::string>> columns_;
  std::function<std::unique_ptr<Tracker>()> create_tracker_;
  std::unique_ptr<Tracker> tracker_;
  std::unique_ptr<Tracker> continued_;  // tracker_ after the pre-pass's frames; null without one
  std::vector<std::unique_ptr<Measure>> measures_;
  std::unique_ptr<HeadPoseStage> pose_;    // null with --pose-correction none
  std::unique_ptr<Measure> pose_columns_;  // the pose's frames.csv columns, first group of columns_
  std::unique_ptr<FramesCsvWriter> csv_;
  std::unique_ptr<StatisticsSink> statistics_;
  nlohmann::json summary_;
  nlohmann::json neutral_origin_;
  nlohmann::json pre_pass_;  // frames and seconds of TrackFirstFrames, null without one
  // Of the frames a resumed run found done: their count, how many were tracked, why the
  // others failed, and the earlier runs' summaries.
  int64_t done_frames_ = 0, done_success_ = 0;
  std::map<std::string, int64_t> done_failures_;
  bool exact_ = false;
  std::string inexact_why_;
  nlohmann::json earlier_runs_ = nlohmann::json::array();
};

// While it lives, SIGINT and SIGTERM set flag() (the pipeline stops after the frame at hand)
// instead of killing the process.
class StopOnInterrupt {
 public:
  StopOnInterrupt();
  ~StopOnInterrupt();
  StopOnInterrupt(const StopOnInterrupt&) = delete;
  StopOnInterrupt& operator=(const StopOnInterrupt&) = delete;
  const std::atomic<bool>* flag() const;
};

// A finished run's outcome from its summary: 0 when complete with faces; otherwise one line
// on stderr and kExitInterrupted, kExitTruncated or kExitNoFace (framework/errors.h).
int RunOutcome(const nlohmann::json& summary, const std::string& out, std::ostream& err = std::cerr);

// The summary on stdout: frames, each value column's statistics, the relations.
void PrintSummary(const nlohmann::json& summary, const std::string& out, std::ostream& os = std::cout);

}  // namespace hemiface::cli
