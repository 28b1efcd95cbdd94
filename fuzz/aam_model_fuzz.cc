// libFuzzer target: AAM model files (backends/aam, AamModel::Load), then the model's use of
// what it read: the crop pyramid of a small image and the mean shape at every level.
// Error is the expected outcome of bad input; anything else escaping is a finding.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "backends/aam/aam_model.h"
#include "framework/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const hemiface::AamModel model = hemiface::AamModel::Load(in, "ibug68");
    const cv::Mat image(48, 48, CV_8UC1, cv::Scalar(128));
    model.Crop(image, model.shape_model().mean() * 10.0 + hemiface::Points::Constant(model.shape_model().num_points(), 2, 24.0));
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.shape_model().num_modes());
    for (int level = 0; level < static_cast<int>(model.levels().size()); ++level) model.LevelShape(zero, level);
  } catch (const hemiface::Error&) {
  }
  return 0;
}
