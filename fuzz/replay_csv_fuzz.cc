// libFuzzer target: landmark CSVs as replay reads them (backends/replay: CreateReplayTracker,
// Track row by row, ReadReplayTimestamps; framework/io/frames_table: ReadFramesCsv), for the
// iBUG 68 scheme and a 3-point scheme (so short headers reach the row parser too). These
// readers take paths, so each input is written to a file first.
// Error is the expected outcome of bad input; anything else escaping is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "backends/replay/replay_tracker.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/io/frames_table.h"
#include "framework/util/errors.h"

namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("hemiface_fuzz_" + std::to_string(getpid()) + "_" + name)).string();
}

// A scheme file with 3 points: one pair and a midline point.
const std::string& SmallScheme() {
  static const std::string path = [] {
    hemiface::LandmarkScheme scheme;
    scheme.name = "three";
    scheme.num_points = 3;
    scheme.pairs = {{2, 0}};
    scheme.midline = {1};
    scheme.normalisation_a = 0;
    scheme.normalisation_b = 2;
    const std::string p = TempPath("scheme.json");
    hemiface::SaveLandmarkScheme(scheme, p);
    return p;
  }();
  return path;
}

void Replay(const std::string& csv, const std::string& scheme) {
  try {
    hemiface::ReplayTrackerOptions options;
    options.landmarks_path = csv;
    options.scheme = scheme;
    const std::unique_ptr<hemiface::Tracker> tracker = hemiface::CreateReplayTracker(options);
    hemiface::Frame frame;
    for (frame.index = 0; frame.index < 10000; ++frame.index) {
      const hemiface::TrackResult result = tracker->Track(frame);
      if (!result.success && result.message.rfind("replay: no landmarks", 0) == 0) break;
    }
  } catch (const hemiface::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string csv = TempPath("landmarks.csv");
  {
    std::ofstream out(csv, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  Replay(csv, "ibug68");
  Replay(csv, SmallScheme());
  try {
    hemiface::ReadReplayTimestamps(csv);
  } catch (const hemiface::Error&) {
  }
  try {
    hemiface::ReadFramesCsv(csv);
  } catch (const hemiface::Error&) {
  }
  return 0;
}
