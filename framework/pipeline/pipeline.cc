#include "framework/pipeline/pipeline.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "framework/util/bounded_queue.h"

namespace hemiface {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A frame's first stage: the tracker's result, or its decode error's message when it has no image.
TrackResult TrackFrame(const Frame& frame, Tracker& tracker) {
  if (frame.decode_error.empty()) return tracker.Track(frame);
  TrackResult track;
  track.message = frame.decode_error;
  return track;
}

// A frame's second stage: the pose step, the measures and the sinks; counts it in `stats`.
void FinishFrame(const Frame& frame, TrackResult* track, const PipelineLane& lane, std::vector<MeasureResult>* results,
                 PipelineStats* stats) {
  if (lane.pose && frame.decode_error.empty()) lane.pose->Process(frame, track);
  for (size_t k = 0; k < lane.measures.size(); ++k) (*results)[k] = lane.measures[k]->Compute(frame, *track);
  for (FrameSink* sink : lane.sinks) sink->Consume(frame, *track, *results);
  ++stats->frames;
  if (track->success) {
    ++stats->frames_success;
  } else {
    ++stats->failure_messages[track->message];
  }
}

// Both stages of one frame in one lane.
void ProcessFrame(const Frame& frame, const PipelineLane& lane, std::vector<MeasureResult>* results, PipelineStats* stats) {
  const Clock::time_point start = Clock::now();
  TrackResult track = TrackFrame(frame, *lane.tracker);
  FinishFrame(frame, &track, lane, results, stats);
  stats->busy_s += SecondsSince(start);
}

struct TrackedFrame {
  Frame frame;
  TrackResult track;
  std::optional<std::string> tracker_state;  // the tracker's SaveState after this frame, for a checkpoint
};

// When the tracker's state is taken for a checkpoint (PipelineCallbacks::checkpoint).
class CheckpointClock {
 public:
  explicit CheckpointClock(const PipelineCallbacks& callbacks)
      : enabled_(static_cast<bool>(callbacks.checkpoint)), interval_s_(callbacks.checkpoint_interval_s) {}
  // After `tracker` tracked a frame: its state when a checkpoint is due (`stopping`: the
  // last frame before a stop request), else none.
  std::optional<std::string> After(const Tracker& tracker, bool stopping) {
    if (!enabled_ || (!stopping && SecondsSince(last_) < interval_s_)) return std::nullopt;
    last_ = Clock::now();
    std::optional<std::string> state = tracker.SaveState();
    enabled_ = state.has_value();
    return state;
  }

 private:
  bool enabled_;
  double interval_s_;
  Clock::time_point last_ = Clock::now();
};

// RunPipeline's first stage in kTwoStages: reads the source and tracks its frames in a thread
// of its own, at most kCapacity frames ahead of the stage that takes them with Next.
class TrackingStage {
 public:
  TrackingStage(VideoSource& source, Tracker& tracker, const PipelineCallbacks& callbacks)
      : source_(source), tracker_(tracker), stop_requested_(callbacks.stop_requested), checkpoints_(callbacks),
        thread_([this] { Run(); }) {}

  // Stops the thread (after the frame it is tracking) if it is still running: the second
  // stage failed.
  ~TrackingStage() {
    queue_.Abandon();
    if (thread_.joinable()) thread_.join();
  }

  // The next tracked frame, in order; false after the last one. Rethrows the source's or the
  // tracker's exception after the frames before it.
  bool Next(TrackedFrame* out) { return queue_.Pop(out); }

  // After Next returned false.
  bool interrupted() const { return interrupted_; }
  double busy_s() const { return busy_s_; }

 private:
  void Run() {
    std::exception_ptr error;
    try {
      while (true) {
        TrackedFrame item;
        if (!source_.Next(&item.frame)) break;
        // A source that keeps a reference to the image may decode the next frame into it
        // while this one waits for the second stage; the built-in sources give up theirs.
        if (item.frame.image.u && item.frame.image.u->refcount > 1) item.frame.image = item.frame.image.clone();
        const Clock::time_point start = Clock::now();
        item.track = TrackFrame(item.frame, tracker_);
        const bool stopping = stop_requested_ && stop_requested_->load();
        item.tracker_state = checkpoints_.After(tracker_, stopping);
        busy_s_ += SecondsSince(start);
        if (!queue_.Push(std::move(item))) break;
        if (stopping) {
          interrupted_ = true;
          break;
        }
      }
    } catch (...) {
      error = std::current_exception();
    }
    queue_.Finish(error);  // publishes interrupted_ and busy_s_ to the thread that reads them
  }

  VideoSource& source_;
  Tracker& tracker_;
  const std::atomic<bool>* stop_requested_;
  CheckpointClock checkpoints_;
  BoundedQueue<TrackedFrame> queue_{4};
  bool interrupted_ = false;
  double busy_s_ = 0;
  std::thread thread_;  // last: starts after every other member is constructed
};

// A lane's worker: takes frames from its queue until the end marker.
class LaneWorker {
 public:
  explicit LaneWorker(const PipelineLane& lane) : lane_(lane), results_(lane.measures.size()) {
    thread_ = std::thread([this] { Run(); });
  }

  // Blocks while the queue is full.
  void Push(const Frame& frame) { queue_.Push(frame); }

  void Finish() {
    queue_.Finish();
    thread_.join();
  }

  int64_t frames_done() const { return frames_done_.load(); }
  // After Finish.
  const PipelineStats& stats() const { return stats_; }
  std::exception_ptr error() const { return error_; }

 private:
  void Run() {
    Frame frame;
    while (queue_.Pop(&frame)) {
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
  BoundedQueue<Frame> queue_{8};
  PipelineStats stats_;  // the worker's own until Finish
  std::atomic<int64_t> frames_done_{0};
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace

PipelineStats RunPipeline(VideoSource& source, Tracker& tracker, const std::vector<Measure*>& measures,
                          const std::vector<FrameSink*>& sinks, const PipelineCallbacks& callbacks,
                          HeadPoseStage* pose, PipelineThreads threads) {
  const Clock::time_point start = Clock::now();
  Clock::time_point last_report = start;
  const PipelineLane lane{&tracker, measures, sinks, pose};
  PipelineStats stats;
  PipelineProgress progress;
  progress.frames_expected = source.info().expected_frames;
  std::vector<MeasureResult> results(measures.size());
  auto report_now_and_then = [&] {
    if (callbacks.progress && SecondsSince(last_report) >= callbacks.progress_interval_s) {
      last_report = Clock::now();
      progress.frames_done = stats.frames;
      progress.elapsed_s = SecondsSince(start);
      callbacks.progress(progress);
    }
  };
  if (threads == PipelineThreads::kTwoStages) {
    TrackingStage tracking(source, tracker, callbacks);
    TrackedFrame item;
    while (tracking.Next(&item)) {
      const Clock::time_point frame_start = Clock::now();
      FinishFrame(item.frame, &item.track, lane, &results, &stats);
      if (item.tracker_state) callbacks.checkpoint(item.frame, *item.tracker_state, stats);
      stats.busy_s += SecondsSince(frame_start);
      report_now_and_then();
    }
    stats.interrupted = tracking.interrupted();
    stats.busy_s += tracking.busy_s();
  } else {
    CheckpointClock checkpoints(callbacks);
    Frame frame;
    while (source.Next(&frame)) {
      const Clock::time_point frame_start = Clock::now();
      TrackResult track = TrackFrame(frame, tracker);
      const bool stopping = callbacks.stop_requested && callbacks.stop_requested->load();
      const std::optional<std::string> tracker_state = checkpoints.After(tracker, stopping);
      FinishFrame(frame, &track, lane, &results, &stats);
      if (tracker_state) callbacks.checkpoint(frame, *tracker_state, stats);
      stats.busy_s += SecondsSince(frame_start);
      report_now_and_then();
      if (stopping) {
        stats.interrupted = true;
        break;
      }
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
