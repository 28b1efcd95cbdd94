#include "cli/pose_step.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "framework/errors.h"

namespace hemiface::cli {

po::options_description PoseOptions(PoseSettings* s) {
  po::options_description pose("Pose step (3-D head pose after the tracker; measures see the face from the front)");
  pose.add_options()
      ("pose-correction", po::value(&s->correction)->default_value(s->correction), "frontal: measure the face as seen from the front (3-D pose fitted per frame); none: in the image plane, no pose step")
      ("max-yaw", po::value(&s->max_yaw_deg)->default_value(s->max_yaw_deg), "frames with the head turned further (degrees) get no measure values")
      ("focal-length", po::value(&s->focal_length_px), "camera focal length in pixels (default 500 * width / 640, as OpenFace)")
      ("image-size", po::value(&s->image_size), "WIDTHxHEIGHT of the video the landmarks came from, for inputs without images")
      ("write-3d", po::bool_switch(&s->write_3d), "also write the fitted 3-D landmarks X_0..X_N, Y_, Z_ (mm, camera frame)");
  return pose;
}

void CheckPoseOptions(const po::variables_map& vm, const PoseSettings& s) {
  if (s.correction != "frontal" && s.correction != "none")
    throw Error(ErrorKind::kUsage, "--pose-correction: expected frontal or none, got '" + s.correction + "'");
  if (vm.count("focal-length") && !(s.focal_length_px > 0 && s.focal_length_px < 1e6))
    throw Error(ErrorKind::kUsage, "--focal-length must be > 0 pixels");
  if (!(s.max_yaw_deg > 0 && s.max_yaw_deg <= 90)) throw Error(ErrorKind::kUsage, "--max-yaw must be in (0, 90] degrees");
  if (s.enabled()) return;
  for (const char* name : {"max-yaw", "focal-length", "image-size", "write-3d", "texture-max-angle"})
    if (Given(vm, name))
      throw Error(ErrorKind::kUsage, std::string("--") + name + " applies to the pose step, which --pose-correction none turns off");
}

std::unique_ptr<HeadPoseStage> CreatePoseStage(const PoseSettings& s, const LandmarkScheme& scheme, const VideoInfo& info,
                                               const std::string& input) {
  if (!s.enabled()) return nullptr;
  const FaceModel3d* model = FaceModelForScheme(scheme.name);
  if (!model || model->num_points != scheme.num_points)
    throw Error(ErrorKind::kUsage, "landmark scheme '" + scheme.name +
                                       "' has no 3-D face model for the pose step; give --pose-correction none");
  int width = info.width, height = info.height;
  if (width <= 0 && s.image_size.empty()) {
    // hemiface's own frames.csv replayed without its video: the size from its summary.json.
    const std::filesystem::path summary = std::filesystem::path(input).parent_path() / "summary.json";
    std::ifstream in(summary);
    const nlohmann::json j = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
    if (j.is_object() && j.contains("input") && j["input"].value("width", 0) > 0 && j["input"].value("height", 0) > 0) {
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
  options.max_yaw_deg = s.max_yaw_deg;
  options.focal_length_px = s.focal_length_px;
  return std::make_unique<HeadPoseStage>(*model, options, width, height);
}

}  // namespace hemiface::cli
