#pragma once
// The pose step's options (--pose-correction, --max-yaw, --focal-length, --image-size,
// --write-3d, --tracker-bias, --turn-calibration) and its construction for a run.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/option_parsing.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/io/video_source.h"
#include "framework/pose/head_pose_stage.h"

namespace hemiface::cli {

struct PoseSettings {
  std::string correction = "frontal";  // frontal | none
  double max_yaw_deg = HeadPoseStageOptions().max_yaw_deg;
  double focal_length_px = 0;
  std::string image_size;  // WIDTHxHEIGHT, for inputs without images
  bool write_3d = false;
  std::string tracker_bias = "auto";  // auto | none | dlib68
  std::string turn_calibration = "all";  // all | jaw | none
  std::string landmarks = "tracker";     // tracker | exact (HeadPoseFitOptions::ForExactLandmarks)

  bool enabled() const { return correction != "none"; }
};

po::options_description PoseOptions(PoseSettings* s);

// --pose-correction other than frontal or none, or another pose option's value out of its
// range: Error(kUsage). (Which options need the pose step: cli/measure_options.h.)
void CheckPoseOptions(const po::variables_map& vm, const PoseSettings& s);

// The pose stage for a run on `scheme` (null when the correction is off). The image size is
// the input's, else --image-size, else (hemiface's own frames.csv replayed without video) the
// one in the summary.json beside `input`. The tracker bias (--tracker-bias auto): the
// pretrained dlib model's table when the landmarks are that model's, i.e. `tracker` is dlib
// with it (by `tracker_settings`' model_sha256), or replay of a file with a summary.json
// beside it that says so (hemiface's own frames.csv). Error(kUsage) when the scheme has no 3-D
// model, the image size is unknown, or --tracker-bias names a table of another scheme.
std::unique_ptr<HeadPoseStage> CreatePoseStage(const PoseSettings& s, const LandmarkScheme& scheme, const VideoInfo& info,
                                               const std::string& input, const std::string& tracker,
                                               const nlohmann::json& tracker_settings);

}  // namespace hemiface::cli
