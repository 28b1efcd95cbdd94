#include "framework/pipeline.h"

#include <chrono>

namespace hemiface {

PipelineStats RunPipeline(VideoSource& source, Tracker& tracker, const std::vector<Measure*>& measures,
                          const std::vector<FrameSink*>& sinks, const PipelineCallbacks& callbacks) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  Clock::time_point last_report = start;
  auto seconds_since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };

  PipelineStats stats;
  PipelineProgress progress;
  progress.frames_expected = source.info().expected_frames;
  Frame frame;
  std::vector<MeasureResult> results(measures.size());
  while (source.Next(&frame)) {
    TrackResult track;
    if (!frame.decode_error.empty()) {
      track.message = frame.decode_error;
    } else {
      track = tracker.Track(frame);
    }
    for (size_t k = 0; k < measures.size(); ++k) results[k] = measures[k]->Compute(frame, track);
    for (FrameSink* sink : sinks) sink->Consume(frame, track, results);

    ++stats.frames;
    if (track.success) {
      ++stats.frames_success;
    } else {
      ++stats.failure_messages[track.message];
    }
    if (callbacks.progress && seconds_since(last_report) >= callbacks.progress_interval_s) {
      last_report = Clock::now();
      progress.frames_done = stats.frames;
      progress.elapsed_s = seconds_since(start);
      callbacks.progress(progress);
    }
    if (callbacks.stop_requested && callbacks.stop_requested->load()) {
      stats.interrupted = true;
      break;
    }
  }
  stats.wall_s = seconds_since(start);
  stats.fps = stats.wall_s > 0 ? static_cast<double>(stats.frames) / stats.wall_s : 0;
  if (callbacks.progress) {
    progress.frames_done = stats.frames;
    progress.elapsed_s = stats.wall_s;
    callbacks.progress(progress);
  }
  return stats;
}

}  // namespace hemiface
