#include "framework/pipeline.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <limits>
#include <memory>
#include <thread>

namespace hemiface {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Tracks, measures and sinks one frame in one lane; counts it in `stats`.
void ProcessFrame(const Frame& frame, const PipelineLane& lane, std::vector<MeasureResult>* results, PipelineStats* stats) {
  const Clock::time_point start = Clock::now();
  TrackResult track;
  if (!frame.decode_error.empty()) {
    track.message = frame.decode_error;
  } else {
    track = lane.tracker->Track(frame);
    if (lane.pose) lane.pose->Process(frame, &track);
  }
  for (size_t k = 0; k < lane.measures.size(); ++k) (*results)[k] = lane.measures[k]->Compute(frame, track);
  for (FrameSink* sink : lane.sinks) sink->Consume(frame, track, *results);
  ++stats->frames;
  if (track.success) {
    ++stats->frames_success;
  } else {
    ++stats->failure_messages[track.message];
  }
  stats->busy_s += SecondsSince(start);
}

// A lane's worker: takes frames from its queue until the end marker.
class LaneWorker {
 public:
  explicit LaneWorker(const PipelineLane& lane) : lane_(lane), results_(lane.measures.size()) {
    thread_ = std::thread([this] { Run(); });
  }

  // Blocks while the queue is full.
  void Push(const Frame& frame) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return queue_.size() < kCapacity; });
    queue_.push_back(frame);
    not_empty_.notify_one();
  }

  void Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    not_empty_.notify_one();
    thread_.join();
  }

  int64_t frames_done() const { return frames_done_.load(); }
  // After Finish.
  const PipelineStats& stats() const { return stats_; }
  std::exception_ptr error() const { return error_; }

 private:
  static constexpr size_t kCapacity = 8;

  void Run() {
    while (true) {
      Frame frame;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        not_empty_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;
        frame = std::move(queue_.front());
        queue_.pop_front();
        not_full_.notify_one();
      }
      // After an error the lane only drains its queue, so the decoder never blocks on it.
      if (error_) continue;
      try {
        ProcessFrame(frame, lane_, &results_, &stats_);
      } catch (...) {
        error_ = std::current_exception();
      }
      frames_done_.store(stats_.frames);
    }
  }

  const PipelineLane& lane_;
  std::vector<MeasureResult> results_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<Frame> queue_;
  bool done_ = false;
  PipelineStats stats_;  // the worker's own until Finish
  std::atomic<int64_t> frames_done_{0};
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace

PipelineStats RunPipeline(VideoSource& source, Tracker& tracker, const std::vector<Measure*>& measures,
                          const std::vector<FrameSink*>& sinks, const PipelineCallbacks& callbacks,
                          HeadPoseStage* pose) {
  const Clock::time_point start = Clock::now();
  Clock::time_point last_report = start;
  const PipelineLane lane{&tracker, measures, sinks, pose};
  PipelineStats stats;
  PipelineProgress progress;
  progress.frames_expected = source.info().expected_frames;
  Frame frame;
  std::vector<MeasureResult> results(measures.size());
  while (source.Next(&frame)) {
    ProcessFrame(frame, lane, &results, &stats);
    if (callbacks.progress && SecondsSince(last_report) >= callbacks.progress_interval_s) {
      last_report = Clock::now();
      progress.frames_done = stats.frames;
      progress.elapsed_s = SecondsSince(start);
      callbacks.progress(progress);
    }
    if (callbacks.stop_requested && callbacks.stop_requested->load()) {
      stats.interrupted = true;
      break;
    }
  }
  stats.wall_s = SecondsSince(start);
  stats.fps = stats.wall_s > 0 ? static_cast<double>(stats.frames) / stats.wall_s : 0;
  if (callbacks.progress) {
    progress.frames_done = stats.frames;
    progress.elapsed_s = stats.wall_s;
    callbacks.progress(progress);
  }
  return stats;
}

std::vector<PipelineStats> RunPipelines(VideoSource& source, const std::vector<PipelineLane>& lanes,
                                        const PipelineCallbacks& callbacks) {
  const Clock::time_point start = Clock::now();
  Clock::time_point last_report = start;
  std::vector<std::unique_ptr<LaneWorker>> workers;
  for (const PipelineLane& lane : lanes) workers.push_back(std::make_unique<LaneWorker>(lane));
  PipelineProgress progress;
  progress.frames_expected = source.info().expected_frames;
  auto report = [&] {
    progress.frames_done = std::numeric_limits<int64_t>::max();
    for (const auto& w : workers) progress.frames_done = std::min(progress.frames_done, w->frames_done());
    if (workers.empty()) progress.frames_done = 0;
    progress.elapsed_s = SecondsSince(start);
    callbacks.progress(progress);
  };
  bool interrupted = false;
  std::exception_ptr source_error;
  try {
    Frame frame;
    while (source.Next(&frame)) {
      // The source may reuse its buffer for the next frame; the lanes share this copy.
      Frame shared = frame;
      shared.image = frame.image.clone();
      for (auto& w : workers) w->Push(shared);
      if (callbacks.progress && SecondsSince(last_report) >= callbacks.progress_interval_s) {
        last_report = Clock::now();
        report();
      }
      if (callbacks.stop_requested && callbacks.stop_requested->load()) {
        interrupted = true;
        break;
      }
    }
  } catch (...) {
    source_error = std::current_exception();
  }
  for (auto& w : workers) w->Finish();
  if (source_error) std::rethrow_exception(source_error);
  for (const auto& w : workers)
    if (w->error()) std::rethrow_exception(w->error());
  const double wall = SecondsSince(start);
  std::vector<PipelineStats> all;
  for (const auto& w : workers) {
    PipelineStats stats = w->stats();  // a copy
    stats.wall_s = wall;
    stats.fps = wall > 0 ? static_cast<double>(stats.frames) / wall : 0;
    stats.interrupted = interrupted;
    all.push_back(std::move(stats));
  }
  if (callbacks.progress) report();
  return all;
}

}  // namespace hemiface
