#pragma once
// One tracker's run of the measures over an input into a folder (frames.csv, summary.json),
// for `measure` and `compare`: MeasureRun.

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/measure_options.h"
#include "cli/run_summary.h"
#include "framework/io/video_source.h"
#include "framework/pipeline/frames_csv_writer.h"
#include "framework/pipeline/pipeline.h"
#include "framework/pipeline/statistics_sink.h"

namespace hemiface::cli {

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

  // Resuming (cli/measure_run_resume.cc).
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
  FramesDone done_;  // by earlier runs, for a resumed run
  bool exact_ = false;
  std::string inexact_why_;
};

}  // namespace hemiface::cli
