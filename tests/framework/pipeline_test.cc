// The streaming pipeline with one tracker and several (RunPipelines): every lane sees every
// frame in order and intact, stops together, and a failing lane neither hangs nor hides its
// error.

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "framework/errors.h"
#include "framework/pipeline.h"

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

}  // namespace
}  // namespace hemiface
