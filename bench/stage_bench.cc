// hemiface_stage_bench VIDEO [--frames N]
//
// Where the time of one frame goes: decoding, the dlib tracker, and each built-in measure,
// timed separately frame by frame in one run (milliseconds per frame and share of the total).
// Shows whether a measure dominates the pipeline. Asserts nothing.

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "backends/dlib/dlib_tracker.h"
#include "framework/io/video_source.h"
#include "framework/util/errors.h"
#include "framework/util/time_format.h"
#include "measures/builtin_measures.h"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

int Run(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: hemiface_stage_bench VIDEO [--frames N]\n";
    return 2;
  }
  const std::string video = argv[1];
  int64_t max_frames = std::numeric_limits<int64_t>::max();
  if (argc == 4 && std::string(argv[2]) == "--frames") max_frames = std::atoll(argv[3]);

  using namespace hemiface;
  std::unique_ptr<VideoSource> source = OpenVideoSource(video, VideoSourceOptions());
  std::unique_ptr<Tracker> tracker = CreateDlibTracker(DlibTrackerOptions());
  MeasureRegistry registry("measure");
  RegisterBuiltinMeasures(&registry);
  MeasureConfig config;
  config.scheme = tracker->scheme();

  // The movement measure needs a neutral face: the first frame's, tracked with its own tracker.
  {
    std::unique_ptr<VideoSource> first = OpenVideoSource(video, VideoSourceOptions());
    std::unique_ptr<Tracker> first_tracker = CreateDlibTracker(DlibTrackerOptions());
    Frame frame;
    TrackResult track;
    if (!first->Next(&frame) || !(track = first_tracker->Track(frame)).success)
      throw Error(ErrorKind::kData, "no face in the first frame of '" + video + "'");
    config.movement.neutral = track.landmarks.points;
  }
  std::vector<std::string> names;
  std::vector<std::unique_ptr<Measure>> measures;
  for (const auto& entry : registry.entries()) {
    names.push_back(entry.name);
    measures.push_back(entry.create(config));
  }

  std::map<std::string, Clock::duration> spent;
  int64_t frames = 0, tracked = 0;
  Frame frame;
  while (frames < max_frames) {
    Clock::time_point t = Clock::now();
    if (!source->Next(&frame)) break;
    spent["decode"] += Clock::now() - t;
    t = Clock::now();
    const TrackResult track = tracker->Track(frame);
    spent["track (dlib)"] += Clock::now() - t;
    for (size_t k = 0; k < measures.size(); ++k) {
      t = Clock::now();
      measures[k]->Compute(frame, track);
      spent["measure " + names[k]] += Clock::now() - t;
    }
    ++frames;
    tracked += track.success ? 1 : 0;
  }
  double total = 0;
  for (const auto& [stage, time] : spent) total += Seconds(time);
  std::cout << "hemiface stage benchmark\n"
            << "date: " << NowIso8601() << "\n"
            << "video: " << video << " (" << source->info().width << "x" << source->info().height << ")\n"
            << "frames: " << frames << " (" << tracked << " tracked)\n"
            << "stages run one after another on one thread (no decode-ahead here)\n";
  for (const auto& [stage, time] : spent) {
    char line[160];
    std::snprintf(line, sizeof(line), "%-22s %8.3f ms/frame  %5.1f%%", stage.c_str(), 1000.0 * Seconds(time) / frames,
                  100.0 * Seconds(time) / total);
    std::cout << line << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const hemiface::Error& e) {
    std::cerr << "hemiface_stage_bench: " << e.what() << "\n";
    return hemiface::ExitCode(e.kind());
  }
}
