#pragma once
// The built-in trackers and the registry that selects them at run time.

#include "backends/aam/aam_tracker.h"
#include "backends/asm/asm_tracker.h"
#include "backends/dlib/dlib_tracker.h"
#include "backends/replay/replay_tracker.h"
#include "framework/core/registry.h"
#include "framework/core/tracker.h"

namespace hemiface {

// Everything any built-in tracker may be configured with.
struct TrackerConfig {
  AamTrackerOptions aam;
  AsmTrackerOptions asm_;  // "asm" is a C++ keyword
  DlibTrackerOptions dlib;
  ReplayTrackerOptions replay;
};

using TrackerRegistry = Registry<Tracker, TrackerConfig>;

// One line per implementation.
void RegisterBuiltinTrackers(TrackerRegistry* registry);

// One photo tracked afresh by the built-in tracker `name` with its default options (e.g. the
// photo a phantom is made from). `settings`, when given, receives the tracker's Describe().
TrackResult TrackPhoto(const std::string& name, const cv::Mat& image, nlohmann::json* settings = nullptr);

}  // namespace hemiface
