#include "backends/builtin_trackers.h"

namespace hemiface {

void RegisterBuiltinTrackers(TrackerRegistry* registry) {
  registry->Add("aam",
                "Active Appearance Model trained by the user (hemiface train --tracker aam; --model), fitted from "
                "the previous frame, detected (dlib HOG) at the start and after loss",
                [](const TrackerConfig& c) { return CreateAamTracker(c.aam); });
  registry->Add("asm",
                "Active Shape Model trained by the user (hemiface train --tracker asm; --model): grey-level profile "
                "search along the contour normals, from the previous frame, detected (dlib HOG) at the start and after loss",
                [](const TrackerConfig& c) { return CreateAsmTracker(c.asm_); });
  registry->Add("dlib",
                "dlib HOG face detector + 68-point shape predictor, pretrained (libdlib-data) or trained by the user "
                "(hemiface train --tracker dlib; --model), tracked from the previous frame with periodic re-detection",
                [](const TrackerConfig& c) { return CreateDlibTracker(c.dlib); });
  registry->Add("replay",
                "reads landmarks from a frames.csv, an OpenFace CSV or a folder of .pts files (--landmarks)",
                [](const TrackerConfig& c) { return CreateReplayTracker(c.replay); });
}

TrackResult TrackPhoto(const std::string& name, const cv::Mat& image, nlohmann::json* settings) {
  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  const std::unique_ptr<Tracker> tracker = trackers.Get(name).create(TrackerConfig());
  Frame frame;
  frame.image = image;
  frame.starts_sequence = true;
  TrackResult result = tracker->Track(frame);
  if (settings) *settings = tracker->Describe();
  return result;
}

}  // namespace hemiface
