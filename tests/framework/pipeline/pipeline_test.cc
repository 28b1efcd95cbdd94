// The streaming pipeline with one tracker and several (RunPipelines): every lane sees every
// frame in order and intact, stops together, and a failing lane neither hangs nor hides its
// error. RunPipeline's two stages (the tracker a frame ahead in a thread of its own) give
// exactly the one-thread results, and keep its stop, progress and error semantics.

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <thread>

#include "framework/pipeline/pipeline.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

// Frames whose every pixel is (index % 251), decoded into one reused buffer, as a video
// decoder may do.
class CountingSource final : public VideoSource {
 public:
  explicit CountingSource(int frames) : frames_(frames) {
    info_.kind = "video";
    info_.expected_frames = frames;
    buffer_.create(24, 32, CV_8UC3);
  }
  bool Next(Frame* frame) override {
    if (next_ >= frames_) return false;
    buffer_.setTo(cv::Scalar::all(next_ % 251));
    frame->index = next_;
    frame->timestamp_s = next_ / 25.0;
    frame->image = buffer_;  // shares the reused buffer
    frame->starts_sequence = next_ == 0;
    ++next_;
    return true;
  }
  const VideoInfo& info() const override { return info_; }

 private:
  int frames_, next_ = 0;
  cv::Mat buffer_;
  VideoInfo info_;
};

// Succeeds when the frame's pixels still say its index; slow by `delay_us`.
class CheckingTracker final : public Tracker {
 public:
  explicit CheckingTracker(int delay_us) : delay_us_(delay_us), scheme_(LandmarkScheme::IBug68()) {}
  TrackResult Track(const Frame& frame) override {
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us_));
    TrackResult r;
    const bool intact = frame.image.at<cv::Vec3b>(5, 5)[0] == frame.index % 251 &&
                        frame.image.at<cv::Vec3b>(20, 30)[2] == frame.index % 251;
    r.success = intact;
    r.message = intact ? "" : "image changed under the tracker";
    if (intact) r.landmarks = Landmarks::AllVisible(Points::Constant(68, 2, static_cast<double>(frame.index)));
    return r;
  }
  const LandmarkScheme& scheme() const override { return scheme_; }
  nlohmann::json Describe() const override { return {}; }

 private:
  int delay_us_;
  LandmarkScheme scheme_;
};

class RecordingSink final : public FrameSink {
 public:
  explicit RecordingSink(int throw_at = -1) : throw_at_(throw_at) {}
  void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>&) override {
    if (frame.index == throw_at_) throw Error(ErrorKind::kOutput, "disk full (simulated)");
    indices.push_back(frame.index);
    all_success = all_success && track.success;
  }
  std::vector<int64_t> indices;
  bool all_success = true;

 private:
  int throw_at_;
};

TEST_CASE("every lane sees every frame, in order and intact though the source reuses its buffer") {
  CountingSource source(300);
  CheckingTracker fast(0), slow(200), slower(500);
  RecordingSink a, b, c;
  const std::vector<PipelineStats> stats =
      RunPipelines(source, {{&fast, {}, {&a}}, {&slow, {}, {&b}}, {&slower, {}, {&c}}});
  REQUIRE(stats.size() == 3);
  for (const RecordingSink* sink : {&a, &b, &c}) {
    REQUIRE(sink->indices.size() == 300);
    for (int64_t i = 0; i < 300; ++i) CHECK(sink->indices[static_cast<size_t>(i)] == i);
    CHECK(sink->all_success);
  }
  for (const PipelineStats& s : stats) {
    CHECK(s.frames == 300);
    CHECK(s.frames_success == 300);
    CHECK_FALSE(s.interrupted);
    CHECK(s.busy_s > 0);
    CHECK(s.busy_s <= s.wall_s * 1.05 + 0.01);
  }
  // The slow lanes were busy longer than the fast one (0.5 ms x 300 = 0.15 s at least).
  CHECK(stats[2].busy_s >= 0.15);
  CHECK(stats[2].busy_s > stats[0].busy_s);
}

TEST_CASE("one lane through RunPipeline gives the same frames") {
  CountingSource source(50);
  CheckingTracker tracker(0);
  RecordingSink sink;
  const PipelineStats stats = RunPipeline(source, tracker, {}, {&sink});
  CHECK(stats.frames == 50);
  CHECK(sink.indices.size() == 50);
  CHECK(sink.all_success);
}

TEST_CASE("a stop request ends every lane at the same frame") {
  CountingSource source(100000);
  CheckingTracker fast(0), slow(100);
  RecordingSink a, b;
  std::atomic<bool> stop{false};
  PipelineCallbacks callbacks;
  callbacks.stop_requested = &stop;
  callbacks.progress_interval_s = 0;
  callbacks.progress = [&](const PipelineProgress& p) {
    if (p.frames_done >= 40) stop.store(true);
  };
  const std::vector<PipelineStats> stats = RunPipelines(source, {{&fast, {}, {&a}}, {&slow, {}, {&b}}}, callbacks);
  CHECK(stats[0].interrupted);
  CHECK(stats[0].frames == stats[1].frames);
  CHECK(a.indices == b.indices);
  CHECK(stats[0].frames >= 40);
  CHECK(stats[0].frames < 100000);
}

TEST_CASE("a lane that throws neither hangs the others nor hides its error") {
  CountingSource source(200);
  CheckingTracker t1(0), t2(50);
  RecordingSink ok, failing(/*throw_at=*/20);
  try {
    RunPipelines(source, {{&t1, {}, {&ok}}, {&t2, {}, {&failing}}});
    FAIL("no exception");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kOutput);
    CHECK(std::string(e.what()) == "disk full (simulated)");
  }
  CHECK(ok.indices.size() == 200);  // the healthy lane finished
  CHECK(failing.indices.size() == 20);
}

// CountingSource with every `broken`-th frame undecodable (an image folder's broken file).
class BrokenFramesSource final : public VideoSource {
 public:
  BrokenFramesSource(int frames, int broken) : counting_(frames), broken_(broken) {}
  bool Next(Frame* frame) override {
    if (!counting_.Next(frame)) return false;
    if (frame->index % broken_ == broken_ - 1) {
      frame->image = cv::Mat();
      frame->decode_error = "cannot decode image 'broken.png'";
    } else {
      frame->decode_error.clear();
    }
    return true;
  }
  const VideoInfo& info() const override { return counting_.info(); }

 private:
  CountingSource counting_;
  int broken_;
};

// A tracker with state: each frame's landmarks follow the previous frame's (a float sum that
// any reordering would change); every 7th frame loses the face. Throws at `throw_at`.
class StatefulTracker final : public Tracker {
 public:
  explicit StatefulTracker(int throw_at = -1) : throw_at_(throw_at), scheme_(LandmarkScheme::IBug68()) {}
  TrackResult Track(const Frame& frame) override {
    if (frame.index == throw_at_) throw Error(ErrorKind::kInput, "tracker failed (simulated)");
    ++tracked;
    TrackResult r;
    if (frame.index % 7 == 3) {
      r.message = "no face detected";
      state_ = 0.1;
      return r;
    }
    state_ = state_ * 1.0000001 + frame.image.at<cv::Vec3b>(3, 4)[1] / 3.0 + std::sin(static_cast<double>(frame.index));
    r.success = true;
    r.confidence = 1.0 / (1.0 + state_ * state_);
    Points points(68, 2);
    for (int p = 0; p < 68; ++p) points.row(p) << state_ + p * 0.37, state_ * 0.5 - p;
    r.landmarks = Landmarks::AllVisible(points);
    return r;
  }
  const LandmarkScheme& scheme() const override { return scheme_; }
  nlohmann::json Describe() const override { return {}; }
  std::optional<std::string> SaveState() const override {
    return std::string(reinterpret_cast<const char*>(&state_), sizeof(state_));
  }
  void RestoreState(const std::string& state) override {
    REQUIRE(state.size() == sizeof(state_));
    std::memcpy(&state_, state.data(), sizeof(state_));
  }
  int tracked = 0;

 private:
  int throw_at_;
  double state_ = 0.1;
  LandmarkScheme scheme_;
};

// Reads the image (as texture measures do) and the landmarks, and keeps state of its own.
class ImageMeasure final : public Measure {
 public:
  std::vector<std::string> ColumnNames() const override { return {"pixel", "running"}; }
  MeasureResult Compute(const Frame& frame, const TrackResult& track) override {
    MeasureResult r;
    if (!track.success) {
      r.message = "no landmarks";
      return r;
    }
    running_ += track.landmarks.points(5, 0);
    r.valid = true;
    r.values = {static_cast<double>(frame.image.at<cv::Vec3b>(10, 11)[0]), running_};
    return r;
  }
  nlohmann::json Describe() const override { return {}; }

 private:
  double running_ = 0;
};

// Everything a sink is given, as text with every double's bits (17 significant digits).
class TranscriptSink final : public FrameSink {
 public:
  explicit TranscriptSink(int throw_at = -1) : throw_at_(throw_at) {}
  void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) override {
    if (frame.index == throw_at_) throw Error(ErrorKind::kOutput, "disk full (simulated)");
    char line[128];
    std::snprintf(line, sizeof line, "%lld %d %.17g %s |", static_cast<long long>(frame.index), track.success ? 1 : 0,
                  track.confidence, track.message.c_str());
    text += line;
    for (Eigen::Index p = 0; p < track.landmarks.points.rows(); ++p) {
      std::snprintf(line, sizeof line, " %.17g,%.17g", track.landmarks.points(p, 0), track.landmarks.points(p, 1));
      text += line;
    }
    for (const MeasureResult& m : measures) {
      text += m.valid ? " valid" : " invalid:" + m.message;
      for (double v : m.values) {
        std::snprintf(line, sizeof line, " %.17g", v);
        text += line;
      }
    }
    text += "\n";
    ++frames;
  }
  std::string text;
  int64_t frames = 0;

 private:
  int throw_at_;
};

struct PipelineRun {
  PipelineStats stats;
  std::string transcript;
};

PipelineRun RunBrokenFrames(PipelineThreads threads) {
  BrokenFramesSource source(500, 11);
  StatefulTracker tracker;
  ImageMeasure measure;
  TranscriptSink sink;
  PipelineRun run;
  run.stats = RunPipeline(source, tracker, {&measure}, {&sink}, {}, nullptr, threads);
  run.transcript = sink.text;
  return run;
}

TEST_CASE("two stages give exactly the one-thread results, decode errors included") {
  const PipelineRun one = RunBrokenFrames(PipelineThreads::kOne);
  const PipelineRun two = RunBrokenFrames(PipelineThreads::kTwoStages);
  CHECK(one.stats.frames == 500);
  CHECK(two.stats.frames == 500);
  CHECK(two.stats.frames_success == one.stats.frames_success);
  CHECK(two.stats.failure_messages == one.stats.failure_messages);
  CHECK(one.stats.failure_messages.at("cannot decode image 'broken.png'") == 45);
  CHECK_FALSE(two.stats.interrupted);
  CHECK(two.transcript == one.transcript);
  CHECK(two.transcript.size() > 500 * 68 * 10);
}

TEST_CASE("two stages: the second sees each frame's image intact though the source reuses its buffer") {
  CountingSource source(200);
  CheckingTracker tracker(0);
  ImageMeasure measure;
  TranscriptSink sink;
  RunPipeline(source, tracker, {&measure}, {&sink}, {}, nullptr, PipelineThreads::kTwoStages);
  REQUIRE(sink.frames == 200);
  // The measure's pixel column is the frame's own index (mod 251) in every row.
  size_t row_start = 0;
  for (int64_t i = 0; i < 200; ++i) {
    const size_t row_end = sink.text.find('\n', row_start);
    const std::string row = sink.text.substr(row_start, row_end - row_start);
    CHECK(row.find(" valid " + std::to_string(i % 251) + " ") != std::string::npos);
    row_start = row_end + 1;
  }
}

TEST_CASE("two stages: a stop request ends after the frame at hand with every tracked frame in the sinks") {
  for (const PipelineThreads threads : {PipelineThreads::kOne, PipelineThreads::kTwoStages}) {
    INFO("threads: " << static_cast<int>(threads));
    CountingSource source(100000);
    StatefulTracker tracker;
    ImageMeasure measure;
    TranscriptSink sink;
    std::atomic<bool> stop{false};
    std::vector<int64_t> reported;
    PipelineCallbacks callbacks;
    callbacks.stop_requested = &stop;
    callbacks.progress_interval_s = 0;
    callbacks.progress = [&](const PipelineProgress& p) {
      reported.push_back(p.frames_done);
      CHECK(p.frames_expected == 100000);
      if (p.frames_done >= 40) stop.store(true);
    };
    const PipelineStats stats = RunPipeline(source, tracker, {&measure}, {&sink}, callbacks, nullptr, threads);
    CHECK(stats.interrupted);
    CHECK(stats.frames >= 40);
    CHECK(stats.frames < 100000);
    CHECK(sink.frames == stats.frames);
    CHECK(tracker.tracked == stats.frames);  // nothing tracked that the sinks did not see
    // Progress counts up one frame at a time (interval 0), then once more at the end.
    REQUIRE(reported.size() == static_cast<size_t>(stats.frames) + 1);
    for (size_t k = 0; k + 1 < reported.size(); ++k) CHECK(reported[k] == static_cast<int64_t>(k) + 1);
    CHECK(reported.back() == stats.frames);
  }
}

TEST_CASE("two stages: a stop already requested still finishes the first frame, as one thread does") {
  for (const PipelineThreads threads : {PipelineThreads::kOne, PipelineThreads::kTwoStages}) {
    CountingSource source(100);
    StatefulTracker tracker;
    TranscriptSink sink;
    std::atomic<bool> stop{true};
    PipelineCallbacks callbacks;
    callbacks.stop_requested = &stop;
    const PipelineStats stats = RunPipeline(source, tracker, {}, {&sink}, callbacks, nullptr, threads);
    CHECK(stats.interrupted);
    CHECK(stats.frames == 1);
    CHECK(sink.frames == 1);
  }
}

TEST_CASE("two stages: a sink's write error stops the tracker and is rethrown, the frames before it written") {
  for (const PipelineThreads threads : {PipelineThreads::kOne, PipelineThreads::kTwoStages}) {
    CountingSource source(100000);
    StatefulTracker tracker;
    TranscriptSink sink(/*throw_at=*/30);
    try {
      RunPipeline(source, tracker, {}, {&sink}, {}, nullptr, threads);
      FAIL("no exception");
    } catch (const Error& e) {
      CHECK(e.kind() == ErrorKind::kOutput);
      CHECK(std::string(e.what()) == "disk full (simulated)");
    }
    CHECK(sink.frames == 30);
    CHECK(tracker.tracked < 100000);  // stopped, not run to the end
  }
}

TEST_CASE("two stages: a tracker's exception is rethrown after the frames before it reached the sinks") {
  std::string transcripts[2];
  for (const PipelineThreads threads : {PipelineThreads::kOne, PipelineThreads::kTwoStages}) {
    CountingSource source(1000);
    StatefulTracker tracker(/*throw_at=*/57);
    ImageMeasure measure;
    TranscriptSink sink;
    try {
      RunPipeline(source, tracker, {&measure}, {&sink}, {}, nullptr, threads);
      FAIL("no exception");
    } catch (const Error& e) {
      CHECK(e.kind() == ErrorKind::kInput);
      CHECK(std::string(e.what()) == "tracker failed (simulated)");
    }
    CHECK(sink.frames == 57);
    transcripts[threads == PipelineThreads::kOne ? 0 : 1] = sink.text;
  }
  CHECK(transcripts[0] == transcripts[1]);
}

}  // namespace
TEST_CASE("checkpoints: the tracker's state after a frame, given once the sinks have the frame; the last one before a stop") {
  // The tracker's state after each frame, tracked on its own.
  std::vector<std::string> reference;
  {
    CountingSource source(300);
    StatefulTracker tracker;
    Frame frame;
    while (source.Next(&frame)) {
      tracker.Track(frame);
      reference.push_back(*tracker.SaveState());
    }
  }
  struct Checkpoint {
    int64_t frame, frames_so_far, frames_in_sink, failures;
    std::string state;
  };
  for (const PipelineThreads threads : {PipelineThreads::kOne, PipelineThreads::kTwoStages}) {
    INFO("threads: " << static_cast<int>(threads));
    // Interval 0: after every frame.
    CountingSource source(300);
    StatefulTracker tracker;
    TranscriptSink sink;
    std::vector<Checkpoint> checkpoints;
    PipelineCallbacks callbacks;
    callbacks.checkpoint_interval_s = 0;
    callbacks.checkpoint = [&](const Frame& frame, const std::string& state, const PipelineStats& so_far) {
      int64_t failures = 0;
      for (const auto& [message, count] : so_far.failure_messages) failures += count;
      checkpoints.push_back({frame.index, so_far.frames, sink.frames, failures, state});
    };
    RunPipeline(source, tracker, {}, {&sink}, callbacks, nullptr, threads);
    REQUIRE(checkpoints.size() == 300);
    for (size_t k = 0; k < checkpoints.size(); ++k) {
      CHECK(checkpoints[k].frame == static_cast<int64_t>(k));
      CHECK(checkpoints[k].frames_so_far == static_cast<int64_t>(k) + 1);
      CHECK(checkpoints[k].frames_in_sink == static_cast<int64_t>(k) + 1);
      CHECK(checkpoints[k].failures == static_cast<int64_t>((k + 4) / 7));  // frames 3, 10, 17, ...
      CHECK(checkpoints[k].state == reference[k]);
    }

    // A long interval: only the stop's checkpoint, after the last frame tracked.
    CountingSource long_source(100000);
    StatefulTracker stopped;
    TranscriptSink stopped_sink;
    std::atomic<bool> stop{false};
    std::vector<Checkpoint> at_stop;
    PipelineCallbacks stopping;
    stopping.stop_requested = &stop;
    stopping.checkpoint_interval_s = 1e9;
    stopping.progress_interval_s = 0;
    stopping.progress = [&](const PipelineProgress& p) {
      if (p.frames_done >= 40) stop.store(true);
    };
    stopping.checkpoint = [&](const Frame& frame, const std::string& state, const PipelineStats& so_far) {
      at_stop.push_back({frame.index, so_far.frames, stopped_sink.frames, 0, state});
    };
    const PipelineStats stats = RunPipeline(long_source, stopped, {}, {&stopped_sink}, stopping, nullptr, threads);
    CHECK(stats.interrupted);
    REQUIRE(at_stop.size() == 1);
    CHECK(at_stop[0].frame == stats.frames - 1);
    CHECK(at_stop[0].frames_in_sink == stats.frames);
    REQUIRE(at_stop[0].frame < static_cast<int64_t>(reference.size()));
    CHECK(at_stop[0].state == reference[static_cast<size_t>(at_stop[0].frame)]);

    // A tracker that cannot save its state: no checkpoints.
    CountingSource plain_source(50);
    CheckingTracker plain(0);
    TranscriptSink plain_sink;
    int calls = 0;
    PipelineCallbacks plain_callbacks;
    plain_callbacks.checkpoint_interval_s = 0;
    plain_callbacks.checkpoint = [&](const Frame&, const std::string&, const PipelineStats&) { ++calls; };
    RunPipeline(plain_source, plain, {}, {&plain_sink}, plain_callbacks, nullptr, threads);
    CHECK(plain_sink.frames == 50);
    CHECK(calls == 0);
  }
}

}  // namespace hemiface
