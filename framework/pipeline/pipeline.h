#pragma once
// The streaming pipeline: video source -> tracker -> measures -> sinks, one frame at a time.
// No frame is kept after the sinks have seen it.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "framework/core/measure.h"
#include "framework/core/tracker.h"
#include "framework/io/video_source.h"
#include "framework/pose/head_pose_stage.h"

namespace hemiface {

// Receives every frame's outcome in order (writers, statistics).
class FrameSink {
 public:
  FrameSink() = default;
  FrameSink(const FrameSink&) = delete;
  FrameSink& operator=(const FrameSink&) = delete;
  virtual ~FrameSink() = default;

  // measures[k] is the result of the k-th measure given to RunPipeline.
  // Throws Error(kOutput) when it cannot write.
  virtual void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) = 0;
};

struct PipelineProgress {
  int64_t frames_done = 0;
  int64_t frames_expected = -1;  // -1 if unknown
  double elapsed_s = 0;
};

struct PipelineStats {
  int64_t frames = 0;
  int64_t frames_success = 0;
  std::map<std::string, int64_t> failure_messages;  // message -> count of frames
  double wall_s = 0;
  double fps = 0;     // frames / wall_s
  double busy_s = 0;  // time spent tracking, measuring and in the sinks, summed over threads (RunPipelines: per lane)
  bool interrupted = false;
};

struct PipelineCallbacks {
  // Called about every progress_interval_s seconds and once at the end.
  std::function<void(const PipelineProgress&)> progress;
  double progress_interval_s = 0.5;
  // When it becomes true the pipeline stops after the current frame (SIGINT).
  const std::atomic<bool>* stop_requested = nullptr;
  // Checkpoints, from which a stopped run can go on exactly (measure --resume): when given,
  // the tracker's SaveState is taken after a frame about every checkpoint_interval_s
  // seconds and after the last frame it tracks before a stop request, and `checkpoint` is
  // called with that frame, that state and the counts so far, once every sink has consumed
  // the frame (in the calling thread; an Error(kOutput) from it stops the pipeline as a
  // sink's does). None when the tracker's SaveState gives std::nullopt. RunPipeline only.
  std::function<void(const Frame& frame, const std::string& tracker_state, const PipelineStats& so_far)> checkpoint;
  double checkpoint_interval_s = 5;
};

// How RunPipeline spreads one video over threads. The results are the same either way.
enum class PipelineThreads {
  kOne,        // every step of every frame in the calling thread, one after the other
  kTwoStages,  // the source and the tracker in a second thread, one frame ahead of this one,
               // which runs the pose step, the measures and the sinks
};

// Runs the pipeline over every frame of `source`. Frames with a decode_error are given to
// sinks as unsuccessful frames with that message (the tracker does not see them).
// With kTwoStages the source and the tracker run in a thread of their own (frames are handed
// over through a bounded queue of 4), and the pose step, measures, sinks and callbacks in the
// calling thread; each stage is sequential, so every result is the one kOne gives (an image
// the source still holds a reference to is copied, as it may decode the next frame into it).
// A stop request stops the tracker after the frame at hand, and the frames it has tracked
// are finished, so the sinks have seen every tracked frame. An exception from the source or
// the tracker is rethrown after the frames before it reached the sinks; one from a sink
// (Error(kOutput)) stops the tracker and is rethrown.
PipelineStats RunPipeline(VideoSource& source, Tracker& tracker, const std::vector<Measure*>& measures,
                          const std::vector<FrameSink*>& sinks, const PipelineCallbacks& callbacks = {},
                          HeadPoseStage* pose = nullptr, PipelineThreads threads = PipelineThreads::kTwoStages);

// One tracker with its measures and sinks, fed by RunPipelines.
struct PipelineLane {
  Tracker* tracker = nullptr;
  std::vector<Measure*> measures;
  std::vector<FrameSink*> sinks;
  HeadPoseStage* pose = nullptr;  // the pose step after the tracker; none when null
};

// Decodes `source` once and runs every lane on every frame, each lane in its own thread
// (frames are handed over through a bounded queue of 8 per lane, so memory stays flat;
// each frame's image is shared read-only). Every lane sees the same frames in order; on a
// stop request decoding stops and every lane finishes the frames already handed to it, so
// all lanes end at the same frame. Returns one PipelineStats per lane (wall_s and fps of
// the whole run, busy_s of the lane). progress reports the frames every lane has finished.
// If a lane throws (a sink's Error(kOutput)), the other lanes still finish and the first
// exception is rethrown after all threads have stopped.
std::vector<PipelineStats> RunPipelines(VideoSource& source, const std::vector<PipelineLane>& lanes,
                                        const PipelineCallbacks& callbacks = {});

}  // namespace hemiface
