#pragma once
// A run's summary.json: what it says as the run starts (status "running": the input, the
// tracker, the pose step, the measures, every option, the versions) and what the run's end
// adds (its frames, statistics, relations, times and status).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "framework/core/measure.h"
#include "framework/core/tracker.h"
#include "framework/io/video_source.h"
#include "framework/pipeline/pipeline.h"
#include "framework/pipeline/statistics_sink.h"
#include "framework/pose/head_pose_stage.h"

namespace hemiface::cli {

// What summary.json opens with.
struct RunOpening {
  std::string command;  // "measure", "compare"
  std::string input;    // as given
  VideoInfo info;
  nlohmann::json tracker;                 // name, description, settings (before its first frame), scheme
  const HeadPoseStage* pose = nullptr;    // null with --pose-correction none
  const Measure* pose_columns = nullptr;  // with the pose step: its frames.csv columns
  nlohmann::json pre_pass;                // the frames tracked before the main pass; null without them
  std::vector<std::string> measure_names;
  std::vector<const Measure*> measures;  // in the order of measure_names
  nlohmann::json options;                // every option with its value
};

// summary.json as the run starts, status "running" (the input's SHA-256 when it is a file).
nlohmann::json OpenSummary(const RunOpening& run);

// The frames a resumed run found done by earlier runs: their count, how many were tracked,
// why the others had no face.
struct FramesDone {
  int64_t frames = 0, success = 0;
  std::map<std::string, int64_t> failures;
};

// Completes `summary` with the main pass's `stats` and the frames `done` before it: the frames
// (with a note when the input ended before the frame count its container announces), the
// tracker's and the pose step's run counts, the statistics and relations, the times, and the
// status: "complete", "interrupted", or "truncated" when the input ended well before that count.
void CompleteSummary(const PipelineStats& stats, const FramesDone& done, const Tracker& tracker, const HeadPoseStage* pose,
                     const StatisticsSink& statistics, nlohmann::json* summary);

}  // namespace hemiface::cli
