#include "cli/pose_options.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "framework/util/errors.h"

namespace hemiface::cli {

po::options_description PoseOptions(PoseSettings* s) {
  po::options_description pose("Pose step (3-D head pose after the tracker; measures see the face from the front)");
  pose.add_options()
      ("pose-correction", po::value(&s->correction)->default_value(s->correction), "frontal: measure the face as seen from the front (3-D pose fitted per frame); none: in the image plane, no pose step")
      ("max-yaw", po::value(&s->max_yaw_deg)->default_value(s->max_yaw_deg), "frames with the head turned further (degrees) get no measure values")
      ("focal-length", po::value(&s->focal_length_px), "camera focal length in pixels (default 500 * width / 640, as OpenFace)")
      ("image-size", po::value(&s->image_size), "WIDTHxHEIGHT of the video the landmarks came from, for inputs without images")
      ("write-3d", po::bool_switch(&s->write_3d), "also write the fitted 3-D landmarks X_0..X_N, Y_, Z_ (mm, camera frame)")
      ("tracker-bias", po::value(&s->tracker_bias)->default_value(s->tracker_bias), "remove the tracker's own pose-dependent landmark placement from the frontal view: auto (the pretrained dlib model's, when the landmarks are its), dlib68 (that table, whatever the tracker), none")
      ("turn-calibration", po::value(&s->turn_calibration)->default_value(s->turn_calibration), "remove from the frontal view each landmark's displacement in proportion to the yaw, measured on this video's frames so far: all (every landmark), jaw (the jaw outline only), none")
      ("pose-landmarks", po::value(&s->landmarks)->default_value(s->landmarks), "what the landmarks are, for the fit of the face's 3-D shape: tracker (a tracker's, whose conventions the 3-D model does not share: a strong prior holds the shape near the mean face), exact (the 3-D model's own points, e.g. synthetic faces made from it: a weak prior, the shape kept mirror-symmetric)");
  return pose;
}

void CheckPoseOptions(const po::variables_map& vm, const PoseSettings& s) {
  if (s.correction != "frontal" && s.correction != "none")
    throw Error(ErrorKind::kUsage, "--pose-correction: expected frontal or none, got '" + s.correction + "'");
  if (vm.count("focal-length") && !(s.focal_length_px > 0 && s.focal_length_px < 1e6))
    throw Error(ErrorKind::kUsage, "--focal-length must be > 0 pixels");
  if (!(s.max_yaw_deg > 0 && s.max_yaw_deg <= 90)) throw Error(ErrorKind::kUsage, "--max-yaw must be in (0, 90] degrees");
  if (s.tracker_bias != "auto" && s.tracker_bias != "none" && s.tracker_bias != "dlib68")
    throw Error(ErrorKind::kUsage, "--tracker-bias: expected auto, none or dlib68, got '" + s.tracker_bias + "'");
  if (s.turn_calibration != "all" && s.turn_calibration != "jaw" && s.turn_calibration != "none")
    throw Error(ErrorKind::kUsage, "--turn-calibration: expected all, jaw or none, got '" + s.turn_calibration + "'");
  if (s.landmarks != "tracker" && s.landmarks != "exact")
    throw Error(ErrorKind::kUsage, "--pose-landmarks: expected tracker or exact, got '" + s.landmarks + "'");
}

namespace {

// The summary.json beside a replayed landmark file (hemiface's own frames.csv), or null.
nlohmann::json SummaryBeside(const std::string& path) {
  if (path.empty()) return nlohmann::json();
  std::ifstream in(std::filesystem::path(path).parent_path() / "summary.json");
  const nlohmann::json j = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  return j.is_object() ? j : nlohmann::json();
}

// The table `setting` (auto | none | dlib68) resolves to for landmarks of `tracker` with
// `tracker_settings` (null: none).
const TrackerPoseBias* ResolveTrackerBias(const std::string& setting, const LandmarkScheme& scheme,
                                          const std::string& tracker, const nlohmann::json& tracker_settings) {
  if (setting == "none") return nullptr;
  const TrackerPoseBias& dlib68 = BuiltinDlib68PoseBias();
  if (setting == "dlib68") {
    if (scheme.name != dlib68.scheme)
      throw Error(ErrorKind::kUsage, "--tracker-bias dlib68 is for the " + dlib68.scheme + " scheme, not '" + scheme.name + "'");
    return &dlib68;
  }
  if (scheme.name != dlib68.scheme) return nullptr;
  if (const TrackerPoseBias* bias = BuiltinTrackerPoseBias(tracker, tracker_settings)) return bias;
  if (tracker == "replay" && tracker_settings.is_object()) {
    const nlohmann::json summary = SummaryBeside(tracker_settings.value("landmarks_path", std::string()));
    if (summary.is_object() && summary.contains("tracker") && summary["tracker"].is_object())
      return BuiltinTrackerPoseBias(summary["tracker"].value("name", std::string()),
                                    summary["tracker"].value("settings", nlohmann::json()));
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<HeadPoseStage> CreatePoseStage(const PoseSettings& s, const LandmarkScheme& scheme, const VideoInfo& info,
                                               const std::string& input, const std::string& tracker,
                                               const nlohmann::json& tracker_settings) {
  if (!s.enabled()) return nullptr;
  const FaceModel3d* model = FaceModelForScheme(scheme.name);
  if (!model || model->num_points != scheme.num_points)
    throw Error(ErrorKind::kUsage, "landmark scheme '" + scheme.name +
                                       "' has no 3-D face model for the pose step; give --pose-correction none");
  int width = info.width, height = info.height;
  if (width <= 0 && s.image_size.empty()) {
    // hemiface's own frames.csv replayed without its video: the size from its summary.json.
    const nlohmann::json j = SummaryBeside(input);
    if (j.is_object() && j.contains("input") && j["input"].is_object() && j["input"].value("width", 0) > 0 &&
        j["input"].value("height", 0) > 0) {
      width = j["input"]["width"].get<int>();
      height = j["input"]["height"].get<int>();
    }
  }
  if (!s.image_size.empty() && info.width > 0)
    throw Error(ErrorKind::kUsage, "--image-size is for inputs without images; this input's frames are " +
                                       std::to_string(info.width) + "x" + std::to_string(info.height));
  if (!s.image_size.empty()) {
    char x = 0, extra = 0;
    if (std::sscanf(s.image_size.c_str(), "%d%c%d%c", &width, &x, &height, &extra) != 3 || (x != 'x' && x != 'X') ||
        width <= 0 || height <= 0 || width > 100000 || height > 100000)
      throw Error(ErrorKind::kUsage, "--image-size: expected WIDTHxHEIGHT in pixels, got '" + s.image_size + "'");
  }
  HeadPoseStageOptions options;
  if (s.landmarks == "exact") options.fit = HeadPoseFitOptions::ForExactLandmarks();
  options.max_yaw_deg = s.max_yaw_deg;
  options.focal_length_px = s.focal_length_px;
  options.tracker_bias = ResolveTrackerBias(s.tracker_bias, scheme, tracker, tracker_settings);
  options.turn_calibration = s.turn_calibration;
  return std::make_unique<HeadPoseStage>(*model, options, width, height);
}

}  // namespace hemiface::cli
